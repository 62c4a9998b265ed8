#pragma once
/// \file march.h
/// The constants, the root finder and the trilinear blend of the sphere trace
/// (marcher.h describes the method), apart from the marcher's OpenVDB types so that
/// the brick march (brick_march_lanes.h) can be compiled per instruction set without
/// OpenVDB. Internal to src/render.

#include <cmath>

namespace hamilton::render::march {

constexpr float kSafety = 0.9f;     ///< κ: fraction of s stepped
constexpr float kMinStep = 0.5f;    ///< voxels
constexpr float kBracket = 0.01f;   ///< voxels: root bracket width to stop at
constexpr float kResidual = 0.005f; ///< voxels: |s| to stop at
constexpr int kMaxRootSteps = 24;

/// Illinois false position on [a, b] with f(a) = fa > 0 ≥ fb = f(b); halving the
/// retained end's value when the same end is kept twice makes it superlinear.
template <typename SampleFn>
inline float findRoot(const SampleFn& f, float a, float fa, float b, float fb, float voxelSize)
{
    const float bracket = kBracket * voxelSize;
    const float residual = kResidual * voxelSize;
    int side = 0;
    for (int i = 0; i < kMaxRootSteps && b - a > bracket; ++i) {
        float m = b - fb * (b - a) / (fb - fa);
        if (!(m > a && m < b)) m = 0.5f * (a + b);
        const float fm = f(m);
        if (std::fabs(fm) < residual) return m;
        if (fm <= 0.0f) {
            b = m;
            fb = fm;
            if (side == -1) fa *= 0.5f;
            side = -1;
        } else {
            a = m;
            fa = fm;
            if (side == 1) fb *= 0.5f;
            side = 1;
        }
    }
    return fa - fb > 0.0f ? b - fb * (b - a) / (fb - fa) : b;
}

/// Trilinear blend of a cell's corners c[4x + 2y + z] at weights (u, v, w), z first,
/// then y, then x: the one order every sampler uses (Marcher::lerpCorners, the brick
/// march at every width), so that they all round alike. V: float or simd::Vec.
template <typename V>
__attribute__((always_inline)) inline V trilinear(const V c[8], const V& u, const V& v, const V& w)
{
    const V c00 = c[0] + w * (c[1] - c[0]);
    const V c01 = c[2] + w * (c[3] - c[2]);
    const V c10 = c[4] + w * (c[5] - c[4]);
    const V c11 = c[6] + w * (c[7] - c[6]);
    const V c0 = c00 + v * (c01 - c00);
    const V c1 = c10 + v * (c11 - c10);
    return c0 + u * (c1 - c0);
}

} // namespace hamilton::render::march
