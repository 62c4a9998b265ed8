#pragma once
/// \file brick_march_lanes.h
/// The brick march, written once over the lane type (util/lanes.h): the sphere trace
/// of marcher.h for N rays side by side in one box's brick (brick.h), N = 1 for a
/// single ray, 4 (SSE) or 8 (AVX2) for the lanes of a packet that enter one box. The
/// sphere traces are chains of dependent loads and arithmetic; N of them side by side
/// overlap where one alone waits. Every lane computes what the scalar text computes
/// for it, operation for operation: the same roundings (no FMA: the files that
/// instantiate it are compiled with -ffp-contract=off), the same order, std::min and
/// std::max's lane choices; so each lane's hit is the N = 1 march's, bitwise
/// (tests/render/brick_march_test.cpp runs every width on the same rays). Lanes that
/// finish, or never entered the box, stay in the lockstep with their results frozen
/// by selects and read no memory (masked gathers).
///
/// Light on purpose (util/lanes.h, brick_layout.h, march.h; no OpenVDB, no
/// intrinsics of its own): brick_march.cpp instantiates it for 1 and 4 lanes in the
/// baseline instruction set, brick_march_avx2.cpp for 8 lanes in a file compiled
/// with -mavx2, where lanes.h's gathers are AVX2 gathers. Internal to src/render.

#include "render/brick_layout.h"
#include "render/march.h"
#include "util/lanes.h"

#include <cstdint>

namespace hamilton::render::detail {

/// Where N lanes march in one box: per lane the origin in the box's index space
/// (o), the direction in voxels per world unit (d), the span [t0, t1] clipped to the
/// box, and invMaxDir (world units per index unit along the lane's major axis);
/// `on`: −1 for the lanes that entered the box, 0 for the others (ignored).
template <int N>
struct LaneStart {
    alignas(4 * N) float ox[N], oy[N], oz[N];
    alignas(4 * N) float dx[N], dy[N], dz[N];
    alignas(4 * N) float t0[N], t1[N], invMaxDir[N];
    alignas(4 * N) std::int32_t on[N];
};

/// The cells (min(int(q), 7) per axis) and the trilinear values of the brick at N
/// points (brick-local index coordinates in [0, 8]³, up to rounding: truncation and
/// the min keep the cell in range); lanes off `m` read nothing and give 0.
template <int N>
HAMILTON_LANE simd::Vec<float, N> sampleBrick(const float* brick, const simd::Vec<float, N>& x,
                                               const simd::Vec<float, N>& y, const simd::Vec<float, N>& z,
                                               const simd::Mask<4, N>& m, simd::Vec<std::int32_t, N>* ci,
                                               simd::Vec<std::int32_t, N>* cj, simd::Vec<std::int32_t, N>* ck)
{
    using F = simd::Vec<float, N>;
    using I = simd::Vec<std::int32_t, N>;
    const I top(kBrickCells - 1), dim(kBrickDim);
    *ci = simd::min(simd::truncToInt(x), top);
    *cj = simd::min(simd::truncToInt(y), top);
    *ck = simd::min(simd::truncToInt(z), top);
    const F u = x - simd::toFloat(*ci), v = y - simd::toFloat(*cj), w = z - simd::toFloat(*ck);
    const I base = (*ci * dim + *cj) * dim + *ck;
    constexpr int sy = kBrickDim, sx = kBrickDim * kBrickDim;
    // The corners in march::trilinear's order, c[4x + 2y + z].
    const F c[8] = {simd::gather(brick, base, m),           simd::gather(brick, base + I(1), m),
                    simd::gather(brick, base + I(sy), m),      simd::gather(brick, base + I(sy + 1), m),
                    simd::gather(brick, base + I(sx), m),      simd::gather(brick, base + I(sx + 1), m),
                    simd::gather(brick, base + I(sx + sy), m), simd::gather(brick, base + I(sx + sy + 1), m)};
    return march::trilinear(c, u, v, w);
}

/// The brick's trilinear value at one point (sampleBrick for one lane).
HAMILTON_LANE float sampleBrick1(const float* brick, float x, float y, float z)
{
    simd::Vec<std::int32_t, 1> i, j, k;
    return sampleBrick<1>(brick, x, y, z, simd::Mask<4, 1>::all(true), &i, &j, &k)[0];
}

/// Marches the lanes of `in` through the brick `brick` with skip masks `masks`
/// (marcher.h's sphere trace: t ← min(t + max(κ s, ½ voxel, skip), t1) until s ≤ 0
/// or t = t1; the skip is the largest level whose mask has the current cell clear).
/// For each lane l of in.on: hit[l], and tHit[l] where it hit (with `anyHit` the end
/// of the step that crossed, else the root refined by march::findRoot). `voxel` in
/// world units. Returns the samples taken (one per lane and sample).
template <int N>
HAMILTON_LANE unsigned marchLanes(const float* brick, const SkipMasks& masks, const LaneStart<N>& in, float voxel,
                                  bool anyHit, bool* hit, float* tHit)
{
    using F = simd::Vec<float, N>;
    using I = simd::Vec<std::int32_t, N>;
    using M = simd::Mask<4, N>;
    const F ox = F::load(in.ox), oy = F::load(in.oy), oz = F::load(in.oz);
    const F dx = F::load(in.dx), dy = F::load(in.dy), dz = F::load(in.dz);
    const F t1 = F::load(in.t1), invMaxDir = F::load(in.invMaxDir);
    // The masks as 32-bit words: word 2 (8 m + i) + (bit ≥ 32) of level m, x-slab i.
    const auto* maskWords = reinterpret_cast<const std::int32_t*>(&masks.near[0][0]);
    I ci, cj, ck; // the cells of the last sample's points
    const auto sample = [&](const F& t, const M& m) HAMILTON_LANE_LAMBDA {
        return sampleBrick<N>(brick, ox + dx * t, oy + dy * t, oz + dz * t, m, &ci, &cj, &ck);
    };
    for (int l = 0; l < N; ++l) hit[l] = false;
    M active = M::load(in.on);
    F t = F::load(in.t0);
    F s = sample(t, active);
    unsigned steps = unsigned(simd::count(active));
    {
        // Starts inside: a hit at the entry; at the end already: done.
        const M inside = active & (s <= F(0.0f));
        for (unsigned b = simd::bits(inside); b; b &= b - 1) {
            const int l = __builtin_ctz(b);
            hit[l] = true;
            tHit[l] = in.t0[l];
        }
        active = simd::andNot(active, inside) & (t < t1);
    }
    const F safety(march::kSafety), minStep(march::kMinStep * voxel), zero(0.0f);
    F skipLength[kSkipLevels];
    for (int m = 0; m < kSkipLevels; ++m) skipLength[m] = F(float(kSkipCells[m]) - 1e-3f) * invMaxDir;
    while (simd::any(active)) {
        // The skip distance of the current points' cells: the largest level whose mask
        // bit (8 j + k of the slab's word) is clear.
        const I bit = (cj << I(3)) + ck;
        const I half = bit >> I(5), bit32 = bit & I(31);
        F skip = zero;
        for (int m = 0; m < kSkipLevels; ++m) {
            const I word = ((ci + I(8 * m)) << I(1)) + half;
            const I set = (simd::gather(maskWords, word, active) >> bit32) & I(1);
            skip = simd::select(set == I(0), skipLength[m], skip);
        }
        const F tn = simd::min(t + simd::max(simd::max(safety * s, minStep), skip), t1);
        const F sn = sample(tn, active);
        steps += unsigned(simd::count(active));
        const M crossed = active & (sn <= zero);
        if (const unsigned crossedBits = simd::bits(crossed)) {
            for (unsigned b = crossedBits; b; b &= b - 1) {
                const int l = __builtin_ctz(b);
                hit[l] = true;
                if (anyHit) {
                    tHit[l] = tn[l];
                } else {
                    const float o[3] = {in.ox[l], in.oy[l], in.oz[l]}, d[3] = {in.dx[l], in.dy[l], in.dz[l]};
                    tHit[l] = march::findRoot(
                        [&](float q) HAMILTON_LANE_LAMBDA {
                            return sampleBrick1(brick, o[0] + d[0] * q, o[1] + d[1] * q, o[2] + d[2] * q);
                        },
                        t[l], s[l], tn[l], sn[l], voxel);
                }
            }
            active = simd::andNot(active, crossed);
        }
        // The lanes still marching move on; those at the box's end stop. ci, cj, ck
        // hold the cells of the points at tn: the marching lanes' new points.
        t = simd::select(active, tn, t);
        s = simd::select(active, sn, s);
        active = active & (t < t1);
    }
    return steps;
}

/// What the set-up of lanes in a box needs of the box and the marcher: the box's
/// world bounds and the index-space position of its first value, the marcher's world
/// origin of index (0, 0, 0), 1 / voxel size and voxel size.
struct BoxFrame {
    float lo[3], hi[3], origin[3];
    float worldOrigin[3];
    float invVoxel, voxel;
};

/// N rays of a packet: world origin, unit direction, [tnear, tfar]; `valid` −1 for
/// the lanes to march, 0 for the others.
template <int N>
struct LaneRays {
    alignas(4 * N) float ox[N], oy[N], oz[N];
    alignas(4 * N) float dx[N], dy[N], dz[N];
    alignas(4 * N) float tnear[N], tfar[N];
    alignas(4 * N) std::int32_t valid[N];
};

/// The form of N world rays that the march marches with (rayForm of brick_march.h
/// is this at one lane): index-space origin, direction in voxels per world unit,
/// 1 / direction (±inf on an axis-parallel ray), and invMax, world units per index
/// unit along the major axis.
template <int N>
struct RayFormLanes {
    simd::Vec<float, N> originIndex[3], dirIndex[3], invDir[3], invMax;
};
template <int N>
HAMILTON_LANE RayFormLanes<N> rayFormLanes(const float worldOrigin[3], float invVoxel, float voxel,
                                           const simd::Vec<float, N> org[3], const simd::Vec<float, N> dir[3])
{
    using F = simd::Vec<float, N>;
    RayFormLanes<N> f;
    const F one(1.0f), inv = one / F(voxel);
    for (int a = 0; a < 3; ++a) {
        f.originIndex[a] = (org[a] - F(worldOrigin[a])) * F(invVoxel);
        f.dirIndex[a] = dir[a] * inv;
        f.invDir[a] = one / dir[a];
    }
    f.invMax = one / simd::max(simd::abs(f.dirIndex[0]), simd::max(simd::abs(f.dirIndex[1]), simd::abs(f.dirIndex[2])));
    return f;
}

/// Clips N rays (world origin `org`, 1 / direction `invDir`) to the box [lo, hi]:
/// [t0, t1] = [tnear, tfar] ∩ the three slabs (the ends of a slab swapped where
/// reversed; std::max/min's lane choices, so a NaN end leaves the span as it was).
/// The lanes whose span is not empty (t0 ≤ t1).
template <int N>
HAMILTON_LANE simd::Mask<4, N> clipLanes(const float lo[3], const float hi[3], const simd::Vec<float, N> org[3],
                                         const simd::Vec<float, N> invDir[3], const simd::Vec<float, N>& tnear,
                                         const simd::Vec<float, N>& tfar, simd::Vec<float, N>* t0,
                                         simd::Vec<float, N>* t1)
{
    using F = simd::Vec<float, N>;
    F a0 = tnear, a1 = tfar;
    for (int a = 0; a < 3; ++a) {
        const F ta = (F(lo[a]) - org[a]) * invDir[a], tb = (F(hi[a]) - org[a]) * invDir[a];
        const auto swap = ta > tb;
        a0 = simd::max(a0, simd::select(swap, tb, ta));
        a1 = simd::min(a1, simd::select(swap, ta, tb));
    }
    *t0 = a0;
    *t1 = a1;
    return a0 <= a1;
}

/// The set-up of N lanes in one box, all at once (rayFormLanes and clipLanes, as a
/// single ray's rayForm and clip): each lane's start is a single ray's, bitwise.
/// Returns the lanes that enter the box.
template <int N>
HAMILTON_LANE unsigned startLanesInBox(const BoxFrame& box, const LaneRays<N>& r, LaneStart<N>& s)
{
    using F = simd::Vec<float, N>;
    using M = simd::Mask<4, N>;
    const F org[3] = {F::load(r.ox), F::load(r.oy), F::load(r.oz)};
    const F dir[3] = {F::load(r.dx), F::load(r.dy), F::load(r.dz)};
    const RayFormLanes<N> f = rayFormLanes<N>(box.worldOrigin, box.invVoxel, box.voxel, org, dir);
    F t0, t1;
    const M on = M::load(r.valid) & clipLanes<N>(box.lo, box.hi, org, f.invDir, F::load(r.tnear), F::load(r.tfar),
                                                 &t0, &t1);
    const F zero(0.0f);
    float* const outs[9] = {s.ox, s.oy, s.oz, s.dx, s.dy, s.dz, s.t0, s.t1, s.invMaxDir};
    const F values[9] = {f.originIndex[0] - F(box.origin[0]), f.originIndex[1] - F(box.origin[1]),
                         f.originIndex[2] - F(box.origin[2]), f.dirIndex[0], f.dirIndex[1], f.dirIndex[2],
                         t0, t1, f.invMax};
    for (int i = 0; i < 9; ++i) simd::select(on, values[i], zero).store(outs[i]);
    on.store(s.on);
    return simd::bits(on);
}

/// The lanes of `rays` set up in the box (startLanesInBox) and marched (marchLanes);
/// `entered`: the lanes that entered it. Returns the samples taken.
template <int N>
HAMILTON_LANE unsigned marchRaysInBox(const BoxFrame& box, const LaneRays<N>& rays, const float* brick,
                                      const SkipMasks& masks, bool anyHit, bool* hit, float* tHit,
                                      unsigned* entered)
{
    LaneStart<N> start;
    *entered = startLanesInBox<N>(box, rays, start);
    return marchLanes<N>(brick, masks, start, box.voxel, anyHit, hit, tHit);
}

/// marchRaysInBox<8> compiled for AVX2 (brick_march_avx2.cpp): call it only where
/// the CPU has AVX2.
unsigned marchRaysInBoxAvx2(const BoxFrame& box, const LaneRays<8>& rays, const float* brick,
                            const SkipMasks& masks, bool anyHit, bool* hit, float* tHit, unsigned* entered);

} // namespace hamilton::render::detail
