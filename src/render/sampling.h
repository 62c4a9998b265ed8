#pragma once
/// \file sampling.h
/// Deterministic random numbers and sample patterns. Every random number is a hash
/// of (seed, pixel, sample, index), never of a thread or a call order, so images do
/// not depend on the thread count; the seed is render.seed, the same for every
/// frame, so frames of the same scene state are the same picture.

#include "core/vec3.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace hamilton::render {

/// SplitMix64's finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mix.
inline std::uint64_t mix64(std::uint64_t z)
{
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

/// A uniform number in [0, 1) from (seed, pixel, sample, index).
inline float random01(int seed, std::uint64_t pixel, int sample, int index)
{
    std::uint64_t h = mix64(std::uint64_t(std::uint32_t(seed)) * 0x9e3779b97f4a7c15ull + pixel);
    h = mix64(h ^ (std::uint64_t(std::uint32_t(sample)) << 32 | std::uint32_t(index)));
    return float(h >> 40) * (1.0f / 16777216.0f); // 24 bits: exactly representable
}

/// The 64 bits that scramble a pixel's sample pattern (two 32-bit seeds,
/// pixelSamplePoint): a hash of (seed, pixel) apart from every random01 value.
inline std::uint64_t pixelScramble(int seed, std::uint64_t pixel)
{
    return mix64(mix64(std::uint64_t(std::uint32_t(seed)) * 0x9e3779b97f4a7c15ull + pixel) ^ 0x50b01u);
}

namespace detail {
inline std::uint32_t reverseBits(std::uint32_t x)
{
    x = (x << 16) | (x >> 16);
    x = ((x & 0x00ff00ffu) << 8) | ((x & 0xff00ff00u) >> 8);
    x = ((x & 0x0f0f0f0fu) << 4) | ((x & 0xf0f0f0f0u) >> 4);
    x = ((x & 0x33333333u) << 2) | ((x & 0xccccccccu) >> 2);
    return ((x & 0x55555555u) << 1) | ((x & 0xaaaaaaaau) >> 1);
}
/// Owen scrambling of x's bits, most significant first: each bit flipped by a hash of
/// the bits above it (Laine–Karras permutation on the reversed word).
inline std::uint32_t owenScramble(std::uint32_t x, std::uint32_t seed)
{
    x = reverseBits(x);
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return reverseBits(x);
}
/// Sobol's second dimension: Σ over the set bits j of i of v_j, v_0 = 2^31, v_j = v_{j−1} ⊕ (v_{j−1} >> 1).
inline std::uint32_t sobolSecond(std::uint32_t i)
{
    std::uint32_t r = 0;
    for (std::uint32_t v = 1u << 31; i != 0; i >>= 1, v ^= v >> 1)
        if (i & 1u) r ^= v;
    return r;
}
} // namespace detail

/// Sample k of a pixel in [0, 1)², 24 bits each: point k of the Sobol' (0, 2)-sequence
/// in base 2 (dimension 0 the van der Corput radical inverse, dimension 1 Sobol's
/// second, whose generator matrix is Pascal's triangle mod 2), each dimension
/// Owen-scrambled by the hash-based nested uniform scramble of Burley (2020,
/// "Practical hash-based Owen scrambling"; the permutation of Laine and Karras 2011)
/// seeded by the two halves of `scramble` (pixelScramble), then XORed with the
/// scrambled point 0 and ½ so that sample 0 is the pixel centre (½, ½). Owen
/// scrambling keeps the sequence's nets and so does an XOR (a digital shift, itself a
/// scramble): every run of 2^m samples from the start is stratified in all 2^m
/// elementary intervals of the pixel (2^m columns, 2^m rows and every shape between),
/// which is what an adaptive round that doubles a pixel's samples needs, while the
/// scrambles decorrelate neighbouring pixels. An edge's coverage error then falls
/// about as N^−3/4 instead of the N^−1/2 of independent rounds. One sample stays the
/// centre's: a jittered single sample measured 8.25 against the centre's 6.06
/// (display RMS, 1/255, classic at 640×360, hard light).
inline void pixelSamplePoint(std::uint64_t scramble, std::uint32_t k, float* u, float* v)
{
    const std::uint32_t sx = std::uint32_t(scramble), sy = std::uint32_t(scramble >> 32);
    const std::uint32_t x0 = detail::owenScramble(0, sx), y0 = detail::owenScramble(0, sy);
    const std::uint32_t x = detail::owenScramble(detail::reverseBits(k), sx) ^ x0 ^ 0x80000000u;
    const std::uint32_t y = detail::owenScramble(detail::sobolSecond(k), sy) ^ y0 ^ 0x80000000u;
    *u = float(x >> 8) * (1.0f / 16777216.0f); // 24 bits: exactly representable, below 1
    *v = float(y >> 8) * (1.0f / 16777216.0f);
}

/// A cosine-weighted direction about the unit normal n from two uniform numbers
/// (Malley's method: uniform on the disc, projected up).
inline Vec3f cosineHemisphere(const Vec3f& n, float u1, float u2)
{
    const float r = std::sqrt(u1);
    const float phi = 6.2831853071795864f * u2;
    const float x = r * std::cos(phi), y = r * std::sin(phi);
    const float z = std::sqrt(std::max(0.0f, 1.0f - u1));
    // An orthonormal basis about n (Duff et al. 2017, "Building an orthonormal basis, revisited").
    const float sign = std::copysign(1.0f, n.z);
    const float a = -1.0f / (sign + n.z);
    const float b = n.x * n.y * a;
    const Vec3f t(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
    const Vec3f bt(b, sign + n.y * n.y * a, -n.y);
    return t * x + bt * y + n * z;
}

/// Point i of the 2D R2 sequence (Roberts 2018, "The unreasonable effectiveness of
/// quasirandom sequences"): frac(s + i·α) with α = (1/g, 1/g²), g = 1.3247… the
/// plastic number, the root of g³ = g + 1. Any run of consecutive points is
/// low-discrepancy and the sequence extends without end (adaptive sampling adds points
/// to a pixel's set); the shift s ∈ [0, 1)² is a per-pixel Cranley–Patterson rotation
/// (random01 of the pixel), so neighbouring pixels do not share a pattern.
inline void r2Point(std::uint32_t i, float shiftX, float shiftY, float* u, float* v)
{
    constexpr double a1 = 0.75487766624669276005, a2 = 0.56984029099805326591;
    double x = double(shiftX) + a1 * double(i), y = double(shiftY) + a2 * double(i);
    x -= std::floor(x);
    y -= std::floor(y);
    *u = std::min(float(x), 0.99999994f); // the float below 1
    *v = std::min(float(y), 0.99999994f);
}

/// A point of the unit disc from [0, 1)², Shirley and Chiu's concentric map (1997):
/// uniform in area, strata stay compact (the thin lens).
inline void concentricDisc(float u1, float u2, float* x, float* y)
{
    const float a = 2.0f * u1 - 1.0f, b = 2.0f * u2 - 1.0f;
    if (a == 0.0f && b == 0.0f) {
        *x = *y = 0.0f;
        return;
    }
    constexpr float kQuarterPi = 0.78539816339744831f;
    float r, phi;
    if (std::fabs(a) > std::fabs(b)) {
        r = a;
        phi = kQuarterPi * (b / a);
    } else {
        r = b;
        phi = 2.0f * kQuarterPi - kQuarterPi * (a / b);
    }
    *x = r * std::cos(phi);
    *y = r * std::sin(phi);
}

/// An orthonormal basis (t, b) about the unit vector n (Duff et al. 2017).
inline void orthonormalBasis(const Vec3f& n, Vec3f* t, Vec3f* b)
{
    const float sign = std::copysign(1.0f, n.z);
    const float a = -1.0f / (sign + n.z);
    const float c = n.x * n.y * a;
    *t = Vec3f(1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x);
    *b = Vec3f(c, sign + n.y * n.y * a, -n.y);
}

/// A direction uniform in solid angle within the cone of half-angle θmax
/// (cos θmax = cosMax) about the unit axis w: cos θ = 1 − u1 (1 − cos θmax),
/// φ = 2π u2 (pdf 1 / (2π (1 − cos θmax))). The cone a sphere light subtends.
inline Vec3f uniformCone(const Vec3f& w, float cosMax, float u1, float u2)
{
    const float cosTheta = 1.0f - u1 * (1.0f - cosMax);
    const float sinTheta = std::sqrt(std::max(0.0f, 1.0f - cosTheta * cosTheta));
    const float phi = 6.2831853071795864f * u2;
    Vec3f t, b;
    orthonormalBasis(w, &t, &b);
    return t * (sinTheta * std::cos(phi)) + b * (sinTheta * std::sin(phi)) + w * cosTheta;
}

/// The Blackman–Harris pixel filter of width 1.5 pixels (Harris 1978, four terms:
/// a = 0.35875, 0.48829, 0.14128, 0.01168), as pbrt and Cycles use it:
/// w(x) = a0 − a1 cos 2πt + a2 cos 4πt − a3 cos 6πt with t = x / 1.5 + ½, x ∈ [−0.75, 0.75]
/// pixels from the pixel centre. Samples are importance-sampled from it, separably
/// (filter importance sampling: each sample has weight 1 and lands in one pixel), so
/// the offset below maps a stratified u ∈ [0, 1) through the inverse of its CDF
/// F(t) = (a0 t − a1 sin 2πt / 2π + a2 sin 4πt / 4π − a3 sin 6πt / 6π) / a0, solved
/// by safeguarded Newton steps to 1e-7 in t (one sin/cos pair per step, the multiple
/// angles by their identities). That costs a few steps per sample, so F⁻¹ is tabulated
/// once at 1025 nodes u_i = i/1024 with its slope 1/F′, and between nodes interpolated
/// by cubic Hermite: within 1e-8 of the solution (checked in
/// tests/render/sampling_test.cpp) except in the 16 intervals at each end, where F′
/// nearly vanishes (w(0) = 6e-5) and Newton steps from the Hermite start take over.
/// Returns x + ½ ∈ [−0.25, 1.25].
constexpr float kBlackmanHarrisWidth = 1.5f; ///< pixels
namespace detail {
/// F(t) − u and F′(t) of the Blackman–Harris CDF above (one sin/cos pair).
inline void blackmanHarrisCdf(double t, double u, double* f, double* df)
{
    constexpr double a0 = 0.35875, a1 = 0.48829, a2 = 0.14128, a3 = 0.01168;
    constexpr double twoPi = 6.283185307179586;
    const double s1 = std::sin(twoPi * t), c1 = std::cos(twoPi * t);
    const double s2 = 2 * s1 * c1, c2 = 2 * c1 * c1 - 1;                    // 4πt
    const double s3 = s1 * (3 - 4 * s1 * s1), c3 = c1 * (4 * c1 * c1 - 3); // 6πt
    *f = (a0 * t - a1 * s1 / twoPi + a2 * s2 / (2 * twoPi) - a3 * s3 / (3 * twoPi)) / a0 - u;
    *df = (a0 - a1 * c1 + a2 * c2 - a3 * c3) / a0;
}
/// F⁻¹(u) in [lo, hi] (F(lo) ≤ u ≤ F(hi)) by Newton steps from t, bisecting where a
/// step leaves the bracket, until a step is below `tolerance`.
inline double blackmanHarrisSolve(double u, double t, double lo, double hi, double tolerance = 1e-7)
{
    for (int it = 0; it < 100; ++it) {
        double f, df;
        blackmanHarrisCdf(t, u, &f, &df);
        if (f > 0) hi = t; else lo = t;
        double next = df > 1e-12 ? t - f / df : 0.5 * (lo + hi);
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi); // Newton left the bracket: bisect
        if (std::fabs(next - t) < tolerance) return next;
        t = next;
    }
    return t;
}
constexpr int kBlackmanHarrisNodes = 1024; ///< intervals of the table
constexpr int kBlackmanHarrisNewtonEnds = 16; ///< intervals at each end solved by Newton
/// F⁻¹ and its slope at the nodes, solved to 1e-13.
struct BlackmanHarrisTable {
    double t[kBlackmanHarrisNodes + 1];
    double slope[kBlackmanHarrisNodes + 1]; ///< dt/du = 1 / F′(t), times the node spacing
    BlackmanHarrisTable()
    {
        for (int i = 0; i <= kBlackmanHarrisNodes; ++i) {
            const double u = double(i) / kBlackmanHarrisNodes;
            t[i] = i == 0 ? 0.0 : i == kBlackmanHarrisNodes ? 1.0 : blackmanHarrisSolve(u, u, 0.0, 1.0, 1e-13);
            double f, df;
            blackmanHarrisCdf(t[i], u, &f, &df);
            slope[i] = 1.0 / (df * kBlackmanHarrisNodes);
        }
    }
};
} // namespace detail

inline float blackmanHarrisOffset(float u)
{
    static const detail::BlackmanHarrisTable table;
    constexpr int n = detail::kBlackmanHarrisNodes, ends = detail::kBlackmanHarrisNewtonEnds;
    const double x = double(u) * n;
    const int i = std::clamp(int(x), 0, n - 1);
    const double a = x - double(i);
    const double t0 = table.t[i], t1 = table.t[i + 1];
    // Cubic Hermite between nodes i and i + 1.
    const double a2 = a * a, a3 = a2 * a;
    double t = (2 * a3 - 3 * a2 + 1) * t0 + (a3 - 2 * a2 + a) * table.slope[i] + (3 * a2 - 2 * a3) * t1 +
               (a3 - a2) * table.slope[i + 1];
    if (i < ends || i >= n - ends) t = detail::blackmanHarrisSolve(double(u), std::clamp(t, t0, t1), t0, t1);
    return float(0.5 + (t - 0.5) * double(kBlackmanHarrisWidth));
}

} // namespace hamilton::render
