#pragma once
/// \file color.h
/// The surface color before lighting (the albedo) of a hit, by
/// `material.color_mode`:
/// - `flat`: material.albedo;
/// - `palette`: the palette over the hit's smooth iteration count;
/// - `orbit_trap`: the palette over the orbit trap distance of the hit point (julia.h:
///   the minimum over the orbit's iterates of the 4D distance to material.trap_point,
///   or to the plane through it with normal material.trap_normal), computed at the hit
///   by the scalar kernel (exact in both paths, no trilinear smoothing).
///
/// The palette of n colors P₀ … P_{n−1} maps a color value v over the range
/// [lo, hi] (material.palette_range) piecewise linearly:
///     u = clamp((v − lo) / (hi − lo), 0, 1) · (n − 1),  i = min(⌊u⌋, n − 2),
///     albedo = P_i (1 − (u − i)) + P_{i+1} (u − i);
/// one color is constant. Without palette_range the range is the volume's own
/// (fractal::Volume::iterationsRange or orbitTrapRange: percentiles at the surface,
/// set by withVolumeRanges), and without a volume (direct mode) that of a probe: the
/// same percentiles of the value interpolated to the crossings of s = 0 along the
/// edges of a 48³ lattice over the volume bounds, so a scene needs no range to show
/// its whole palette. The trap is not infinite where an orbit trap is computed: the
/// iterate z₁ always exists.

#include "core/params.h"
#include "fractal/julia.h"
#include "render/ray.h"

#include <vector>

namespace hamilton::fractal {
struct Volume;
}

namespace hamilton::render {

/// The albedo of hits (see the file comment).
class Coloring {
public:
    /// Takes material.palette_range when given, else probes the set (direct mode).
    /// The palette must not be empty in the palette modes (validate.h refuses it
    /// with its location; here a ValueError).
    explicit Coloring(const FrameParams& params);

    /// The albedo at a hit (its position and smooth iteration count), linear RGB.
    Vec3f albedoAt(const Hit& hit) const;
    /// The color of the interior (a camera inside the solid): the flat albedo, or
    /// the palette's last color.
    Vec3f insideAlbedo() const;
    /// The palette at color value v over [low(), high()] (the flat albedo in flat mode).
    Vec3f paletteAt(float v) const;
    /// The orbit trap distance at a world point (+∞ unless the mode is orbit_trap).
    double orbitTrapAt(const Vec3d& p) const;

    ColorMode mode() const { return mMode; }
    double low() const { return mLow; }
    double high() const { return mHigh; }

private:
    ColorMode mMode;
    Vec3f mAlbedo;
    std::vector<Vec3f> mPalette;
    double mLow = 0, mHigh = 1;
    FractalParams mFractal;
    fractal::OrbitTrap mTrap;
};

/// `params` with material.palette_range set to the volume's own range of the color
/// value (iterations or orbit trap, by the color mode) when the scene gives none and
/// the volume has one; otherwise `params` unchanged.
FrameParams withVolumeRanges(const FrameParams& params, const fractal::Volume* volume);

/// The probe's range of the color value of `params` (see the file comment): its
/// 2nd and 98th percentiles. [N, N + 1] (N = max_iterations) or [0, 1] when the probe
/// finds no surface point.
void probeRange(const FrameParams& params, double* low, double* high);

} // namespace hamilton::render
