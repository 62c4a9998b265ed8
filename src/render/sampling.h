#pragma once
/// \file sampling.h
/// Deterministic random numbers and sample patterns. Every random number is a hash
/// of (frame, pixel, sample, index), never of a thread or a call order, so images do
/// not depend on the thread count.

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

/// A uniform number in [0, 1) from (frame, pixel, sample, index).
inline float random01(int frame, std::uint64_t pixel, int sample, int index)
{
    std::uint64_t h = mix64(std::uint64_t(std::uint32_t(frame)) * 0x9e3779b97f4a7c15ull + pixel);
    h = mix64(h ^ (std::uint64_t(std::uint32_t(sample)) << 32 | std::uint32_t(index)));
    return float(h >> 40) * (1.0f / 16777216.0f); // 24 bits: exactly representable
}

/// Sub-pixel offset in [0, 1)² of sample k of n, stratified on a ⌈√n⌉ × ⌈n/⌈√n⌉⌉ grid
/// and jittered in its cell; n == 1 gives the pixel centre (½, ½).
inline void stratifiedOffset(int k, int n, float jitterX, float jitterY, float* dx, float* dy)
{
    if (n <= 1) {
        *dx = 0.5f;
        *dy = 0.5f;
        return;
    }
    const int cols = int(std::ceil(std::sqrt(double(n))));
    const int rows = (n + cols - 1) / cols;
    *dx = (float(k % cols) + jitterX) / float(cols);
    *dy = (float(k / cols) + jitterY) / float(rows);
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
/// by safeguarded Newton steps to 1e-6 pixel. Returns x + ½ ∈ [−0.25, 1.25].
constexpr float kBlackmanHarrisWidth = 1.5f; ///< pixels
inline float blackmanHarrisOffset(float u)
{
    constexpr double a0 = 0.35875, a1 = 0.48829, a2 = 0.14128, a3 = 0.01168;
    constexpr double twoPi = 6.283185307179586;
    double lo = 0.0, hi = 1.0, t = double(u);
    for (int it = 0; it < 40; ++it) {
        const double f = (a0 * t - a1 * std::sin(twoPi * t) / twoPi + a2 * std::sin(2 * twoPi * t) / (2 * twoPi) -
                          a3 * std::sin(3 * twoPi * t) / (3 * twoPi)) / a0 - double(u);
        if (f > 0) hi = t; else lo = t;
        const double df = (a0 - a1 * std::cos(twoPi * t) + a2 * std::cos(2 * twoPi * t) -
                           a3 * std::cos(3 * twoPi * t)) / a0;
        double next = df > 1e-12 ? t - f / df : 0.5 * (lo + hi);
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi); // Newton left the bracket: bisect
        if (std::fabs(next - t) < 1e-7) {
            t = next;
            break;
        }
        t = next;
    }
    return float(0.5 + (t - 0.5) * double(kBlackmanHarrisWidth));
}

} // namespace hamilton::render
