// The brick march for single rays and for the lanes of packets (brick_march.h): the
// one march of brick_march_lanes.h at 1 and 4 lanes (compiled here, baseline x86-64:
// SSE2) and at 8 (brick_march_avx2.cpp). CMakeLists.txt compiles this file with
// -ffp-contract=off, as the AVX2 one: no FMA may be formed in either, so that every
// width rounds alike.

#include "render/brick_march.h"

#include "util/check.h"

namespace hamilton::render::detail {

namespace {

/// The time stamp counter (rdtsc), for TraceCounters::marchCycles.
inline unsigned long long cycles() { return __builtin_ia32_rdtsc(); }

/// Sets up lanes [first, first + n) of `lanes` as lanes 0 … n − 1 of `start` (those
/// that miss the box, and lanes n … N − 1, off and zero) and counts the boxes entered.
/// Every lane is written once (no memset first: `rep stos` cost 10 % of this).
template <int N>
void startLanes(const Box& box, const Marcher& marcher, const Lane* lanes, int first, int n, LaneStart<N>& start,
                TraceCounters& counters)
{
    for (int l = 0; l < N; ++l) {
        Vec3f o, d;
        if (l < n && startLane(box, marcher, lanes[first + l], &o, &d, &start.t0[l], &start.t1[l], &start.invMaxDir[l])) {
            start.ox[l] = o.x, start.oy[l] = o.y, start.oz[l] = o.z;
            start.dx[l] = d.x, start.dy[l] = d.y, start.dz[l] = d.z;
            start.on[l] = -1;
            ++counters.boxes;
        } else {
            start.ox[l] = start.oy[l] = start.oz[l] = 0.0f;
            start.dx[l] = start.dy[l] = start.dz[l] = 0.0f;
            start.t0[l] = start.t1[l] = start.invMaxDir[l] = 0.0f;
            start.on[l] = 0;
        }
    }
}

/// Lanes [first, first + n) of a packet (n ≤ N) marched N wide.
template <int N>
void marchGroup(const BrickSet& bricks, const Marcher& marcher, unsigned primID, const Lane* lanes, int first, int n,
                bool anyHit, TraceCounters& counters, bool* hit, float* tHit)
{
    const Box& box = bricks.boxes[primID];
    LaneStart<N> start;
    startLanes(box, marcher, lanes, first, n, start, counters);
    bool h[N];
    float t[N];
    if constexpr (N == 8)
        counters.steps += marchLanesAvx2(bricks.brick(box), bricks.skipMasks[primID], start, marcher.voxelSize(),
                                         anyHit, h, t);
    else
        counters.steps += marchLanes<N>(bricks.brick(box), bricks.skipMasks[primID], start, marcher.voxelSize(),
                                        anyHit, h, t);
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
    static const int width = __builtin_cpu_supports("avx2") ? 8 : 4;
    return width;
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
