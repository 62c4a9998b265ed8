#pragma once
/// \file sampling.h
/// Deterministic random numbers and sample patterns. Every random number is a hash
/// of (frame, pixel, sample, index), never of a thread or a call order, so images do
/// not depend on the thread count.

#include "core/vec3.h"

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

} // namespace hamilton::render
