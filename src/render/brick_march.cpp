// The brick march for single rays and for the lanes of packets (brick_march.h): the
// one march of brick_march_lanes.h at 1 and 4 lanes (compiled here, baseline x86-64:
// SSE2) and at 8 (brick_march_avx2.cpp). CMakeLists.txt compiles this file with
// -ffp-contract=off, as the AVX2 one: no FMA may be formed in either, so that every
// width rounds alike.

#include "render/brick_march.h"

#include "util/check.h"
#include "util/cpu.h"

namespace hamilton::render::detail {

namespace {

/// The time stamp counter (rdtsc), for TraceCounters::marchCycles.
inline unsigned long long cycles() { return __builtin_ia32_rdtsc(); }

/// Lanes [first, first + n) of a packet (n ≤ N) set up and marched N wide in box
/// `primID` (marchRaysInBox: the set-up of startLane, N lanes at once).
template <int N>
void marchGroup(const BrickSet& bricks, const Marcher& marcher, unsigned primID, const Lane* lanes, int first, int n,
                bool anyHit, TraceCounters& counters, bool* hit, float* tHit)
{
    const Box& box = bricks.boxes[primID];
    BoxFrame frame;
    const Vec3f worldOrigin = marcher.worldOrigin();
    for (int a = 0; a < 3; ++a) {
        frame.lo[a] = box.lo[a];
        frame.hi[a] = box.hi[a];
        frame.origin[a] = box.origin[a];
    }
    frame.worldOrigin[0] = worldOrigin.x, frame.worldOrigin[1] = worldOrigin.y, frame.worldOrigin[2] = worldOrigin.z;
    frame.invVoxel = marcher.invVoxelSize();
    frame.voxel = marcher.voxelSize();
    LaneRays<N> rays;
    for (int l = 0; l < N; ++l) {
        // Lanes past n: a valid ray (+x) that is off.
        const Lane& lane = lanes[first + (l < n ? l : 0)];
        rays.ox[l] = lane.org[0], rays.oy[l] = lane.org[1], rays.oz[l] = lane.org[2];
        rays.dx[l] = lane.dir.x, rays.dy[l] = lane.dir.y, rays.dz[l] = lane.dir.z;
        rays.tnear[l] = lane.tnear, rays.tfar[l] = lane.tfar;
        rays.valid[l] = l < n ? -1 : 0;
    }
    bool h[N];
    float t[N];
    unsigned entered;
    if constexpr (N == 8)
        counters.steps += marchRaysInBoxAvx2(frame, rays, bricks.brick(box), bricks.skipMasks[primID], anyHit, h, t,
                                             &entered);
    else
        counters.steps += marchRaysInBox<N>(frame, rays, bricks.brick(box), bricks.skipMasks[primID], anyHit, h, t,
                                            &entered);
    counters.boxes += unsigned(__builtin_popcount(entered));
    for (int l = 0; l < n; ++l) {
        hit[first + l] = h[l];
        if (h[l]) tHit[first + l] = t[l];
    }
}

} // namespace

bool marchBox(const BrickSet& bricks, unsigned primID, const RayForm& ray, const float org[3], float tnear,
              float tfar, float voxelSize, bool anyHit, TraceCounters& counters, float* tHit)
{
    const Box& box = bricks.boxes[primID];
    LaneStart<1> start;
    if (!clip(box, org, ray.invDir, tnear, tfar, &start.t0[0], &start.t1[0])) return false;
    const unsigned long long c0 = counters.timing ? cycles() : 0;
    const Vec3f o = ray.originIndex - Vec3f(box.origin[0], box.origin[1], box.origin[2]);
    start.ox[0] = o.x, start.oy[0] = o.y, start.oz[0] = o.z;
    start.dx[0] = ray.dirIndex.x, start.dy[0] = ray.dirIndex.y, start.dz[0] = ray.dirIndex.z;
    start.invMaxDir[0] = ray.invMaxDirIndex;
    start.on[0] = -1;
    bool hit;
    counters.steps += marchLanes<1>(bricks.brick(box), bricks.skipMasks[primID], start, voxelSize, anyHit, &hit, tHit);
    ++counters.boxes;
    if (counters.timing) counters.marchCycles += cycles() - c0;
    return hit;
}

int marchWidth()
{
    return util::cpuFeatures().avx2 ? 8 : 4;
}

void marchLaneGroup(const BrickSet& bricks, const Marcher& marcher, unsigned primID, const Lane* lanes, int count,
                    bool anyHit, int width, TraceCounters& counters, bool* hit, float* tHit)
{
    HAMILTON_CHECK(count >= 1 && count <= 8);
    HAMILTON_CHECK(width == 1 || width == 4 || (width == 8 && marchWidth() == 8));
    const unsigned long long c0 = counters.timing ? cycles() : 0;
    for (int first = 0; first < count; first += width) {
        const int n = std::min(width, count - first);
        if (width == 8) marchGroup<8>(bricks, marcher, primID, lanes, first, n, anyHit, counters, hit, tHit);
        else if (width == 4) marchGroup<4>(bricks, marcher, primID, lanes, first, n, anyHit, counters, hit, tHit);
        else marchGroup<1>(bricks, marcher, primID, lanes, first, n, anyHit, counters, hit, tHit);
    }
    if (counters.timing) counters.marchCycles += cycles() - c0;
}

} // namespace hamilton::render::detail
