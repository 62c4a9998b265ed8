#pragma once
/// \file brick_march.h
/// The sphere trace of marcher.h inside one box's brick (brick.h): marchBox for one
/// ray, and two batched kernels for the lanes of a packet that enter one box, with
/// the same roundings, so that each lane's hit is marchBox's, bitwise: marchBox8,
/// up to eight lanes in AVX2 lockstep with gathered corners and skip masks (the
/// kernel and its helpers alone are compiled for AVX2), and marchBox4, up to four
/// lanes in SSE, where the CPU has no AVX2. The accelerator's Embree callbacks call
/// marchBox for single rays (rtcIntersect1, rtcOccluded1) and one of the two for
/// packets (rtcIntersect8, rtcOccluded8), once for each box a ray enters
/// (accelerator.cpp). Inline: they are the hot loop of a frame. Internal to src/render.

#include "render/brick.h"
#include "render/marcher.h"
#include "render/ray.h"
#include "util/check.h"

#include <immintrin.h>
#include <x86intrin.h>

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
inline bool marchBox(const BrickSet& bricks, unsigned primID, const RayForm& ray, const float org[3], float tnear,
                     float tfar, float voxelSize, bool anyHit, TraceCounters& counters, float* tHit)
{
    float t0, t1;
    if (!clip(bricks.boxes[primID], org, ray.invDir, tnear, tfar, &t0, &t1)) return false;
    const unsigned long long c0 = counters.timing ? __rdtsc() : 0;
    const Box& box = bricks.boxes[primID];
    const Vec3f o = ray.originIndex - Vec3f(box.origin[0], box.origin[1], box.origin[2]);
    const Vec3f d = ray.dirIndex;
    const float* brick = bricks.brick(box);
    const SkipMasks& masks = bricks.skipMasks[primID];
    const float invMaxDir = ray.invMaxDirIndex;
    const auto skip = [&](float t) __attribute__((always_inline)) {
        const int i = std::min(int(o.x + d.x * t), kBrickCells - 1),
                  j = std::min(int(o.y + d.y * t), kBrickCells - 1),
                  k = std::min(int(o.z + d.z * t), kBrickCells - 1);
        const int bit = 8 * j + k;
        for (int m = kSkipLevels - 1; m >= 0; --m)
            if (!((masks.near[m][i] >> bit) & 1u)) return (float(kSkipCells[m]) - 1e-3f) * invMaxDir;
        return 0.0f;
    };
    const bool hit = march::sphereTrace(
        [&](float t) __attribute__((always_inline)) { return brickSample(brick, o.x + d.x * t, o.y + d.y * t, o.z + d.z * t); },
        t0, t1, voxelSize, tHit, &counters.steps, anyHit, skip);
    ++counters.boxes;
    if (counters.timing) counters.marchCycles += __rdtsc() - c0;
    return hit;
}

/// The root of a lane whose step from (t, s) to (tn, sn) crossed the surface
/// (sn ≤ 0 < s), the lane marching from box index o along d: march::findRoot on the
/// brick's trilinear field, as marchBox does.
inline float rootInLane(const float* brick, const float o[3], const float d[3], float t, float s, float tn, float sn,
                        float voxel)
{
    return march::findRoot(
        [&](float q) { return brickSample(brick, o[0] + d[0] * q, o[1] + d[1] * q, o[2] + d[2] * q); }, t, s, tn, sn,
        voxel);
}

/// One lane of a packet for marchBox4: its world origin, direction and [tnear, tfar].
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

/// marchBox for up to four lanes of a packet in one box, in SSE lockstep: the
/// sphere traces are chains of dependent loads and arithmetic, and four of them
/// side by side overlap where one alone waits. Every lane computes what marchBox
/// computes for it, operation for operation (the same roundings: no FMA, the
/// same order; max/min on positive finite values), so its hit is marchBox's,
/// bitwise; tests/render/accelerator_test.cpp checks packets against single rays.
inline void marchBox4(const BrickSet& bricks, const Marcher& marcher, unsigned primID, const Lane* lanes, int count,
                      bool anyHit, TraceCounters& counters, bool* hit, float* tHit)
{
    HAMILTON_CHECK(count >= 1 && count <= 4); // the lanes past `count` stay inactive
    const Box& box = bricks.boxes[primID];
    const float* brick = bricks.brick(box);
    const SkipMasks& masks = bricks.skipMasks[primID];
    const float voxel = marcher.voxelSize();
    const unsigned long long c0 = counters.timing ? __rdtsc() : 0;
    alignas(16) float ox[4] = {}, oy[4] = {}, oz[4] = {}, dx[4] = {}, dy[4] = {}, dz[4] = {};
    alignas(16) float t[4] = {}, t1[4] = {}, invMaxDir[4] = {};
    bool active[4] = {false, false, false, false};
    for (int l = 0; l < count; ++l) {
        hit[l] = false;
        Vec3f o, d;
        if (!startLane(box, marcher, lanes[l], &o, &d, &t[l], &t1[l], &invMaxDir[l])) continue;
        ox[l] = o.x, oy[l] = o.y, oz[l] = o.z;
        dx[l] = d.x, dy[l] = d.y, dz[l] = d.z;
        active[l] = true;
        ++counters.boxes;
    }
    const __m128 vox = _mm_load_ps(ox), voy = _mm_load_ps(oy), voz = _mm_load_ps(oz);
    const __m128 vdx = _mm_load_ps(dx), vdy = _mm_load_ps(dy), vdz = _mm_load_ps(dz);
    const __m128i seven = _mm_set1_epi32(kBrickCells - 1);
    alignas(16) int ci[4], cj[4], ck[4];
    // s at t for the active lanes (0 for the others), and their cells in ci/cj/ck:
    // brickSample four wide, lerpCorners' order.
    const auto sample4 = [&](__m128 vt) __attribute__((always_inline)) {
        const __m128 x = _mm_add_ps(vox, _mm_mul_ps(vdx, vt));
        const __m128 y = _mm_add_ps(voy, _mm_mul_ps(vdy, vt));
        const __m128 z = _mm_add_ps(voz, _mm_mul_ps(vdz, vt));
        const auto cell = [&](__m128 q) {
            const __m128i i = _mm_cvttps_epi32(q);
            const __m128i over = _mm_cmpgt_epi32(i, seven);
            return _mm_or_si128(_mm_and_si128(over, seven), _mm_andnot_si128(over, i)); // min(i, 7)
        };
        const __m128i i = cell(x), j = cell(y), k = cell(z);
        const __m128 u = _mm_sub_ps(x, _mm_cvtepi32_ps(i)), v = _mm_sub_ps(y, _mm_cvtepi32_ps(j)),
                     w = _mm_sub_ps(z, _mm_cvtepi32_ps(k));
        _mm_store_si128(reinterpret_cast<__m128i*>(ci), i);
        _mm_store_si128(reinterpret_cast<__m128i*>(cj), j);
        _mm_store_si128(reinterpret_cast<__m128i*>(ck), k);
        alignas(16) float c[8][4] = {};
        for (int l = 0; l < 4; ++l) {
            if (!active[l]) continue;
            float corners[8];
            Marcher::gatherCorners(brick + (ci[l] * kBrickDim + cj[l]) * kBrickDim + ck[l], kBrickDim * kBrickDim,
                                   kBrickDim, corners);
            for (int n = 0; n < 8; ++n) c[n][l] = corners[n];
        }
        const auto lerp = [](__m128 a, __m128 b, __m128 f) { return _mm_add_ps(a, _mm_mul_ps(f, _mm_sub_ps(b, a))); };
        const __m128 c00 = lerp(_mm_load_ps(c[0]), _mm_load_ps(c[1]), w);
        const __m128 c01 = lerp(_mm_load_ps(c[2]), _mm_load_ps(c[3]), w);
        const __m128 c10 = lerp(_mm_load_ps(c[4]), _mm_load_ps(c[5]), w);
        const __m128 c11 = lerp(_mm_load_ps(c[6]), _mm_load_ps(c[7]), w);
        return lerp(lerp(c00, c01, v), lerp(c10, c11, v), u);
    };
    __m128 vt = _mm_load_ps(t);
    const __m128 vt1 = _mm_load_ps(t1);
    alignas(16) float sv[4], tn[4], snv[4], skip[4];
    _mm_store_ps(sv, sample4(vt));
    unsigned steps = 0;
    int live = 0;
    for (int l = 0; l < 4; ++l) {
        if (!active[l]) continue;
        ++steps;
        if (sv[l] <= 0.0f) { // starts inside: hit at the entry
            hit[l] = true;
            tHit[l] = t[l];
            active[l] = false;
        } else if (!(t[l] < t1[l])) {
            active[l] = false;
        } else {
            ++live;
        }
    }
    const __m128 safety = _mm_set1_ps(march::kSafety), minStep = _mm_set1_ps(march::kMinStep * voxel);
    while (live > 0) {
        // Skip distances of the current points' cells (ci/cj/ck hold them).
        for (int l = 0; l < 4; ++l) {
            skip[l] = 0.0f;
            if (!active[l]) continue;
            const int bit = 8 * cj[l] + ck[l];
            for (int m = kSkipLevels - 1; m >= 0; --m)
                if (!((masks.near[m][ci[l]] >> bit) & 1u)) {
                    skip[l] = (float(kSkipCells[m]) - 1e-3f) * invMaxDir[l];
                    break;
                }
        }
        const __m128 s4 = _mm_load_ps(sv);
        const __m128 step = _mm_max_ps(_mm_max_ps(_mm_mul_ps(safety, s4), minStep), _mm_load_ps(skip));
        const __m128 vtn = _mm_min_ps(_mm_add_ps(vt, step), vt1);
        _mm_store_ps(tn, vtn);
        _mm_store_ps(snv, sample4(vtn));
        _mm_store_ps(t, vt);
        for (int l = 0; l < 4; ++l) {
            if (!active[l]) continue;
            ++steps;
            if (snv[l] <= 0.0f) {
                hit[l] = true;
                if (anyHit) {
                    tHit[l] = tn[l];
                } else {
                    const float ol[3] = {ox[l], oy[l], oz[l]}, dl[3] = {dx[l], dy[l], dz[l]};
                    tHit[l] = rootInLane(brick, ol, dl, t[l], sv[l], tn[l], snv[l], voxel);
                }
                active[l] = false;
                --live;
                continue;
            }
            t[l] = tn[l];
            sv[l] = snv[l];
            if (!(t[l] < t1[l])) {
                active[l] = false;
                --live;
            }
        }
        vt = _mm_load_ps(t);
    }
    counters.steps += steps;
    if (counters.timing) counters.marchCycles += __rdtsc() - c0;
}

/// AVX2 helpers of marchBox8 (functions, not lambdas: GCC does not give a lambda its
/// enclosing function's target).
namespace avx2 {
__attribute__((target("avx2"), always_inline)) inline __m256 lerp(__m256 a, __m256 b, __m256 f)
{
    return _mm256_add_ps(a, _mm256_mul_ps(f, _mm256_sub_ps(b, a)));
}

/// The cells and trilinear values of eight points (brickSample eight wide, in
/// lerpCorners' order); lanes outside `mask` read nothing and give 0.
__attribute__((target("avx2"), always_inline)) inline __m256 sample(const float* brick, __m256 x, __m256 y, __m256 z,
                                                                   __m256 mask, __m256i* ci, __m256i* cj, __m256i* ck)
{
    const __m256i seven = _mm256_set1_epi32(kBrickCells - 1), dim = _mm256_set1_epi32(kBrickDim);
    *ci = _mm256_min_epi32(_mm256_cvttps_epi32(x), seven);
    *cj = _mm256_min_epi32(_mm256_cvttps_epi32(y), seven);
    *ck = _mm256_min_epi32(_mm256_cvttps_epi32(z), seven);
    const __m256 u = _mm256_sub_ps(x, _mm256_cvtepi32_ps(*ci)), v = _mm256_sub_ps(y, _mm256_cvtepi32_ps(*cj)),
                 w = _mm256_sub_ps(z, _mm256_cvtepi32_ps(*ck));
    const __m256i base =
        _mm256_add_epi32(_mm256_mullo_epi32(_mm256_add_epi32(_mm256_mullo_epi32(*ci, dim), *cj), dim), *ck);
    const __m256 zero = _mm256_setzero_ps();
    constexpr int sy = kBrickDim, sx = kBrickDim * kBrickDim;
#define HAMILTON_CORNER(offset) \
    _mm256_mask_i32gather_ps(zero, brick, _mm256_add_epi32(base, _mm256_set1_epi32(offset)), mask, 4)
    const __m256 c00 = lerp(HAMILTON_CORNER(0), HAMILTON_CORNER(1), w);
    const __m256 c01 = lerp(HAMILTON_CORNER(sy), HAMILTON_CORNER(sy + 1), w);
    const __m256 c10 = lerp(HAMILTON_CORNER(sx), HAMILTON_CORNER(sx + 1), w);
    const __m256 c11 = lerp(HAMILTON_CORNER(sx + sy), HAMILTON_CORNER(sx + sy + 1), w);
#undef HAMILTON_CORNER
    return lerp(lerp(c00, c01, v), lerp(c10, c11, v), u);
}
} // namespace avx2

/// marchBox4 for up to eight lanes in AVX2 lockstep, with the corners and the skip
/// masks gathered by AVX2 gathers instead of lane by lane: every lane still computes
/// what marchBox computes for it, operation for operation (no FMA: the AVX2 target
/// does not enable it; the same order), so its hit is marchBox's, bitwise
/// (tests/render/accelerator_test.cpp). The accelerator calls it for the lanes of an
/// 8-ray packet that enter one box, where the CPU has AVX2.
__attribute__((target("avx2"))) inline void marchBox8(const BrickSet& bricks, const Marcher& marcher, unsigned primID,
                                                      const Lane* lanes, int count, bool anyHit,
                                                      TraceCounters& counters, bool* hit, float* tHit)
{
    HAMILTON_CHECK(count >= 1 && count <= 8); // the lanes past `count` stay inactive
    const Box& box = bricks.boxes[primID];
    const float* brick = bricks.brick(box);
    // The masks as 32-bit words: word 2 (8 m + i) + (bit ≥ 32) of level m, x-slab i.
    const auto* maskWords = reinterpret_cast<const int*>(&bricks.skipMasks[primID].near[0][0]);
    const float voxel = marcher.voxelSize();
    const unsigned long long c0 = counters.timing ? __rdtsc() : 0;
    alignas(32) float ox[8] = {}, oy[8] = {}, oz[8] = {}, dx[8] = {}, dy[8] = {}, dz[8] = {};
    alignas(32) float t[8] = {}, t1[8] = {}, invMaxDir[8] = {};
    alignas(32) int on[8] = {};
    for (int l = 0; l < count; ++l) {
        hit[l] = false;
        Vec3f o, d;
        if (!startLane(box, marcher, lanes[l], &o, &d, &t[l], &t1[l], &invMaxDir[l])) continue;
        ox[l] = o.x, oy[l] = o.y, oz[l] = o.z;
        dx[l] = d.x, dy[l] = d.y, dz[l] = d.z;
        on[l] = -1;
        ++counters.boxes;
    }
    const __m256 vox = _mm256_load_ps(ox), voy = _mm256_load_ps(oy), voz = _mm256_load_ps(oz);
    const __m256 vdx = _mm256_load_ps(dx), vdy = _mm256_load_ps(dy), vdz = _mm256_load_ps(dz);
    const __m256 vt1 = _mm256_load_ps(t1), vinv = _mm256_load_ps(invMaxDir);
    const __m256i one = _mm256_set1_epi32(1);
    __m256i ci, cj, ck; // the cells of the last sample's points
    // s at t for the lanes of `mask` (0 for the others).
#define HAMILTON_SAMPLE8(vt, mask)                                                                            \
    avx2::sample(brick, _mm256_add_ps(vox, _mm256_mul_ps(vdx, vt)), _mm256_add_ps(voy, _mm256_mul_ps(vdy, vt)), \
                 _mm256_add_ps(voz, _mm256_mul_ps(vdz, vt)), mask, &ci, &cj, &ck)
    __m256 active = _mm256_castsi256_ps(_mm256_load_si256(reinterpret_cast<const __m256i*>(on)));
    __m256 vt = _mm256_load_ps(t);
    __m256 sv = HAMILTON_SAMPLE8(vt, active);
    unsigned steps = unsigned(__builtin_popcount(unsigned(_mm256_movemask_ps(active))));
    {
        // Starts inside: a hit at the entry; past the end: done.
        const __m256 inside = _mm256_and_ps(active, _mm256_cmp_ps(sv, _mm256_setzero_ps(), _CMP_LE_OQ));
        const int in = _mm256_movemask_ps(inside);
        for (int l = 0; l < count; ++l)
            if ((in >> l) & 1) hit[l] = true, tHit[l] = t[l];
        active = _mm256_andnot_ps(inside, active);
        active = _mm256_and_ps(active, _mm256_cmp_ps(vt, vt1, _CMP_LT_OQ));
    }
    const __m256 safety = _mm256_set1_ps(march::kSafety), minStep = _mm256_set1_ps(march::kMinStep * voxel);
    __m256 skipLength[kSkipLevels];
    for (int m = 0; m < kSkipLevels; ++m)
        skipLength[m] = _mm256_mul_ps(_mm256_set1_ps(float(kSkipCells[m]) - 1e-3f), vinv);
    while (_mm256_movemask_ps(active)) {
        // The skip distance of the current points' cells: the largest level whose mask
        // bit (8 j + k of the slab's word) is clear.
        const __m256i bit = _mm256_add_epi32(_mm256_slli_epi32(cj, 3), ck);
        const __m256i half = _mm256_srli_epi32(bit, 5), bit32 = _mm256_and_si256(bit, _mm256_set1_epi32(31));
        __m256 skip = _mm256_setzero_ps();
        for (int m = 0; m < kSkipLevels; ++m) {
            const __m256i word = _mm256_add_epi32(_mm256_slli_epi32(_mm256_add_epi32(ci, _mm256_set1_epi32(8 * m)), 1), half);
            const __m256i bits = _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), maskWords, word,
                                                             _mm256_castps_si256(active), 4);
            const __m256i set = _mm256_and_si256(_mm256_srlv_epi32(bits, bit32), one);
            const __m256 clear = _mm256_castsi256_ps(_mm256_cmpeq_epi32(set, _mm256_setzero_si256()));
            skip = _mm256_blendv_ps(skip, skipLength[m], clear);
        }
        const __m256 step = _mm256_max_ps(_mm256_max_ps(_mm256_mul_ps(safety, sv), minStep), skip);
        const __m256 vtn = _mm256_min_ps(_mm256_add_ps(vt, step), vt1);
        const __m256 snv = HAMILTON_SAMPLE8(vtn, active);
        steps += unsigned(__builtin_popcount(unsigned(_mm256_movemask_ps(active))));
        const __m256 crossed = _mm256_and_ps(active, _mm256_cmp_ps(snv, _mm256_setzero_ps(), _CMP_LE_OQ));
        if (const int hits = _mm256_movemask_ps(crossed)) {
            alignas(32) float tl[8], tnl[8], sl[8], snl[8];
            _mm256_store_ps(tl, vt);
            _mm256_store_ps(tnl, vtn);
            _mm256_store_ps(sl, sv);
            _mm256_store_ps(snl, snv);
            for (int l = 0; l < count; ++l) {
                if (!((hits >> l) & 1)) continue;
                hit[l] = true;
                if (anyHit) {
                    tHit[l] = tnl[l];
                } else {
                    const float ol[3] = {ox[l], oy[l], oz[l]}, dl[3] = {dx[l], dy[l], dz[l]};
                    tHit[l] = rootInLane(brick, ol, dl, tl[l], sl[l], tnl[l], snl[l], voxel);
                }
            }
            active = _mm256_andnot_ps(crossed, active);
        }
        // The lanes still marching move on; those at the box's end stop.
        vt = _mm256_blendv_ps(vt, vtn, active);
        sv = _mm256_blendv_ps(sv, snv, active);
        active = _mm256_and_ps(active, _mm256_cmp_ps(vt, vt1, _CMP_LT_OQ));
        // ci, cj, ck hold the cells of the points at vtn: the marching lanes' new points.
    }
#undef HAMILTON_SAMPLE8
    counters.steps += steps;
    if (counters.timing) counters.marchCycles += __rdtsc() - c0;
}

} // namespace hamilton::render::detail
