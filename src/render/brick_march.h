#pragma once
/// \file brick_march.h
/// The sphere trace of marcher.h inside one box's brick (brick.h), as the
/// accelerator's Embree callbacks call it (accelerator.cpp), once for each box a ray
/// enters: marchBox for single rays (rtcIntersect1, rtcOccluded1), marchLaneGroup for
/// the lanes of a packet (rtcIntersect8, rtcOccluded8) that enter one box, up to eight
/// in AVX2 lockstep where the CPU has AVX2 (marchWidth()), else up to four in SSE. All
/// of them run the one march of brick_march_lanes.h, at 1, 4 or 8 lanes, so each
/// lane's hit is marchBox's, bitwise. This header holds a single ray's set-up (its
/// form in the box's index space and its clip to the box: brick_march_lanes.h's
/// rayFormLanes and clipLanes at one lane, the packets' set-up text); the march itself
/// is compiled in brick_march.cpp and brick_march_avx2.cpp. Internal to src/render.

#include "render/brick.h"
#include "render/marcher.h"
#include "render/ray.h"

#include <algorithm>
#include <cmath>

namespace hamilton::render::detail {

/// The ray being traced, as the box marches need it (set once per ray, not per box):
/// index-space origin, direction in voxels per world unit, and 1/direction.
struct RayForm {
    Vec3f originIndex;
    Vec3f dirIndex;
    float invDir[3];
    float invMaxDirIndex; ///< world units per index unit along the ray's major axis
};

/// The form of the world ray (origin, direction) that the box marches march with
/// (rayFormLanes at one lane: the packets' set-up is the same text).
inline RayForm rayForm(const Marcher& marcher, const Vec3f& origin, const Vec3f& direction)
{
    using F = simd::Vec<float, 1>;
    const Vec3f w = marcher.worldOrigin();
    const float worldOrigin[3] = {w.x, w.y, w.z};
    const F org[3] = {origin.x, origin.y, origin.z}, dir[3] = {direction.x, direction.y, direction.z};
    const RayFormLanes<1> l = rayFormLanes<1>(worldOrigin, marcher.invVoxelSize(), marcher.voxelSize(), org, dir);
    RayForm f;
    f.originIndex = Vec3f(l.originIndex[0][0], l.originIndex[1][0], l.originIndex[2][0]);
    f.dirIndex = Vec3f(l.dirIndex[0][0], l.dirIndex[1][0], l.dirIndex[2][0]);
    f.invMaxDirIndex = l.invMax[0];
    for (int a = 0; a < 3; ++a) f.invDir[a] = l.invDir[a][0];
    return f;
}

/// Clips the ray to the box: [t0, t1] ∩ [tnear, tfar]; false when empty. `invDir`
/// is 1/dir (±inf for an axis-parallel ray: the slab test still holds). clipLanes at
/// one lane.
inline bool clip(const Box& b, const float org[3], const float invDir[3], float tnear, float tfar, float* t0,
                 float* t1)
{
    using F = simd::Vec<float, 1>;
    const F o[3] = {org[0], org[1], org[2]}, inv[3] = {invDir[0], invDir[1], invDir[2]};
    F a, c;
    const bool in = clipLanes<1>(b.lo, b.hi, o, inv, F(tnear), F(tfar), &a, &c)[0];
    *t0 = a[0];
    *t1 = c[0];
    return in;
}

/// Marches the ray `ray` (world origin `org`) through box `primID` of `bricks` over
/// [tnear, tfar]; `anyHit`: stop at the first sign change, unrefined. `voxelSize` in
/// world units; `counters` gets the samples, the box and (when timing) the cycles.
/// The march of brick_march_lanes.h for one lane.
bool marchBox(const BrickSet& bricks, unsigned primID, const RayForm& ray, const float org[3], float tnear,
              float tfar, float voxelSize, bool anyHit, TraceCounters& counters, float* tHit);

/// One lane of a packet for marchLaneGroup: its world origin, direction and [tnear, tfar].
struct Lane {
    float org[3];
    Vec3f dir;
    float tnear, tfar;
};

/// The most lanes that marchLaneGroup marches in lockstep on this CPU: 8 with AVX2,
/// else 4 (SSE2, which every x86-64 CPU has).
int marchWidth();

/// Marches `count` lanes of a packet (1 ≤ count ≤ 8) through box `primID` of
/// `bricks`, `width` at a time in lockstep (1, 4, or 8 where the CPU has AVX2:
/// marchWidth() is the fastest; every width gives the same answers, bitwise, which
/// tests/render/brick_march_test.cpp checks). For each lane l: hit[l], and tHit[l]
/// where it hit, marchBox's answer for that lane; `counters` as marchBox's.
void marchLaneGroup(const BrickSet& bricks, const Marcher& marcher, unsigned primID, const Lane* lanes, int count,
                    bool anyHit, int width, TraceCounters& counters, bool* hit, float* tHit);

} // namespace hamilton::render::detail
