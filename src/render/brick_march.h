#pragma once
/// \file brick_march.h
/// The sphere trace of marcher.h inside one box's brick (brick.h), as the
/// accelerator's Embree callbacks call it (accelerator.cpp), once for each box a ray
/// enters: marchBox for single rays (rtcIntersect1, rtcOccluded1), marchLaneGroup for
/// the lanes of a packet (rtcIntersect8, rtcOccluded8) that enter one box, up to eight
/// in AVX2 lockstep where the CPU has AVX2 (kMarchWidth), else up to four in SSE. All
/// of them run the one march of brick_march_lanes.h, at 1, 4 or 8 lanes, so each
/// lane's hit is marchBox's, bitwise. This header holds the set-up of a ray (its form
/// in the box's index space and its clip to the box); the march itself is compiled in
/// brick_march.cpp and brick_march_avx2.cpp. Internal to src/render.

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

/// The form of the world ray (origin, direction) that the box marches march with.
inline RayForm rayForm(const Marcher& marcher, const Vec3f& origin, const Vec3f& direction)
{
    RayForm f;
    f.originIndex = marcher.indexFromWorld(origin);
    const float inv = 1.0f / marcher.voxelSize();
    f.dirIndex = Vec3f(direction.x * inv, direction.y * inv, direction.z * inv);
    f.invMaxDirIndex =
        1.0f / std::max(std::fabs(f.dirIndex.x), std::max(std::fabs(f.dirIndex.y), std::fabs(f.dirIndex.z)));
    f.invDir[0] = 1.0f / direction.x;
    f.invDir[1] = 1.0f / direction.y;
    f.invDir[2] = 1.0f / direction.z;
    return f;
}

/// Clips the ray to the box: [t0, t1] ∩ [tnear, tfar]; false when empty. `invDir`
/// is 1/dir (±inf for an axis-parallel ray: the slab test still holds).
inline bool clip(const Box& b, const float org[3], const float invDir[3], float tnear, float tfar, float* t0,
                 float* t1)
{
    float lo = tnear, hi = tfar;
    for (int a = 0; a < 3; ++a) {
        const float inv = invDir[a];
        float ta = (b.lo[a] - org[a]) * inv, tb = (b.hi[a] - org[a]) * inv;
        if (ta > tb) std::swap(ta, tb);
        lo = std::max(lo, ta);
        hi = std::min(hi, tb);
    }
    *t0 = lo;
    *t1 = hi;
    return lo <= hi;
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

/// Where lane `lane` marches in `box`: its origin in the box's index space, its
/// direction in voxels per world unit, its [t, t1] clipped to the box and its
/// invMaxDirIndex; false when it misses the box (marchBox's set-up, for one lane).
inline bool startLane(const Box& box, const Marcher& marcher, const Lane& lane, Vec3f* o, Vec3f* d, float* t,
                      float* t1, float* invMaxDir)
{
    const RayForm f = rayForm(marcher, Vec3f(lane.org[0], lane.org[1], lane.org[2]), lane.dir);
    float a, b;
    if (!clip(box, lane.org, f.invDir, lane.tnear, lane.tfar, &a, &b)) return false;
    *t = a;
    *t1 = b;
    *o = f.originIndex - Vec3f(box.origin[0], box.origin[1], box.origin[2]);
    *d = f.dirIndex;
    *invMaxDir = f.invMaxDirIndex;
    return true;
}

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
