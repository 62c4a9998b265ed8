#include "render/color.h"

#include "core/validate.h"
#include "fractal/volume.h"
#include "util/error.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hamilton::render {

namespace {

constexpr int kProbeCells = 48;                       ///< lattice points per axis
constexpr double kRangeLow = 0.02, kRangeHigh = 0.98; ///< as the volume's (grid_assembly.cpp)

/// The trap the material asks for (fractal::orbitTrapFor without the volume header's weight).
fractal::OrbitTrap trapOf(const MaterialParams& m)
{
    fractal::OrbitTrap t;
    t.isPlane = m.trapShape == TrapShape::Plane;
    t.point = m.trapPoint;
    const double len = norm(m.trapNormal);
    t.normal = len > 0 ? m.trapNormal / len : Quatd(1, 0, 0, 0);
    return t;
}

/// The Julia sample of a world point, with the trap when `trap` is set, in the
/// scene's surface mode.
fractal::JuliaSample sampleAt(const FractalParams& f, const Vec3d& p, const fractal::OrbitTrap* trap)
{
    const Quatd z0 = fractal::slicePoint(f, p);
    return f.surface == SurfaceMode::Escape ? fractal::iterateEscape(z0, f, trap) : fractal::iterate(z0, f, trap);
}

} // namespace

Coloring::Coloring(const FrameParams& p)
    : mMode(p.material.colorMode), mAlbedo(p.material.albedo), mFractal(p.fractal), mTrap(trapOf(p.material))
{
    if (mMode == ColorMode::Flat) return;
    if (const std::optional<Problem> problem = materialProblem(p.material)) throw ValueError(problem->message);
    for (const Vec3d& c : p.material.palette) mPalette.emplace_back(c);
    if (p.material.hasPaletteRange) {
        mLow = p.material.paletteLow;
        mHigh = p.material.paletteHigh;
    } else {
        probeRange(p, &mLow, &mHigh);
    }
    if (!(mLow < mHigh) || !std::isfinite(mLow) || !std::isfinite(mHigh))
        throw ValueError("material.palette_range: expected finite lo < hi, got [" + std::to_string(mLow) + ", " +
                         std::to_string(mHigh) + "]");
}

Vec3f Coloring::paletteAt(float v) const
{
    if (mPalette.empty()) return mAlbedo;
    if (mPalette.size() == 1) return mPalette[0];
    const double t = std::clamp((double(v) - mLow) / (mHigh - mLow), 0.0, 1.0);
    const float u = float(t) * float(mPalette.size() - 1);
    const std::size_t i = std::min(std::size_t(u), mPalette.size() - 2);
    const float f = u - float(i);
    return mPalette[i] * (1.0f - f) + mPalette[i + 1] * f;
}

double Coloring::orbitTrapAt(const Vec3d& p) const
{
    if (mMode != ColorMode::OrbitTrap) return std::numeric_limits<double>::infinity();
    return sampleAt(mFractal, p, &mTrap).orbitTrap;
}

Vec3f Coloring::albedoAt(const Hit& hit) const
{
    switch (mMode) {
    case ColorMode::Flat: return mAlbedo;
    case ColorMode::Palette: return paletteAt(hit.iterations);
    case ColorMode::OrbitTrap: return paletteAt(float(orbitTrapAt(Vec3d(hit.position))));
    }
    return mAlbedo;
}

Vec3f Coloring::insideAlbedo() const
{
    return mMode == ColorMode::Flat || mPalette.empty() ? mAlbedo : mPalette.back();
}

FrameParams withVolumeRanges(const FrameParams& params, const fractal::Volume* volume)
{
    const MaterialParams& m = params.material;
    if (m.hasPaletteRange || !volume || m.colorMode == ColorMode::Flat) return params;
    const fractal::ValueRange& r =
        m.colorMode == ColorMode::OrbitTrap ? volume->orbitTrapRange : volume->iterationsRange;
    if (r.isEmpty()) return params;
    FrameParams out = params;
    out.material.hasPaletteRange = true;
    out.material.paletteLow = r.low;
    out.material.paletteHigh = r.high;
    return out;
}

void probeRange(const FrameParams& params, double* low, double* high)
{
    const FractalParams& f = params.fractal;
    const VolumeParams& v = params.volume;
    const bool trap = params.material.colorMode == ColorMode::OrbitTrap;
    const fractal::OrbitTrap t = trapOf(params.material);
    const Vec3d extent = v.boundsMax - v.boundsMin;
    const double g = std::max({extent.x, extent.y, extent.z}) / kProbeCells;
    const double eps = f.surface == SurfaceMode::Escape ? 0.0 : f.epsilonFor(v.voxelSize);
    constexpr int n = kProbeCells + 1;
    std::vector<double> s(size_t(n) * n * n), c(s.size());
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) {
                const fractal::JuliaSample js = sampleAt(f, v.boundsMin + Vec3d(i * g, j * g, k * g), trap ? &t : nullptr);
                const size_t at = (size_t(i) * n + j) * n + k;
                s[at] = f.surface == SurfaceMode::Escape ? js.distance
                                                         : fractal::signedDistance(js, escapeLimits(f).bailout) - eps;
                c[at] = trap ? js.orbitTrap : js.smoothIterations;
            }
    // The value at each crossing of s = 0 along a lattice edge, as the volume's range.
    std::vector<double> values;
    const size_t step[3] = {size_t(n) * n, size_t(n), 1};
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) {
                const size_t at = (size_t(i) * n + j) * n + k;
                const bool next[3] = {i + 1 < n, j + 1 < n, k + 1 < n};
                for (int a = 0; a < 3; ++a) {
                    if (!next[a]) continue;
                    const size_t b = at + step[a];
                    if (!std::isfinite(s[at]) || !std::isfinite(s[b]) || (s[at] < 0) == (s[b] < 0)) continue;
                    const double w = s[at] / (s[at] - s[b]);
                    const double value = c[at] + w * (c[b] - c[at]);
                    if (std::isfinite(value)) values.push_back(value);
                }
            }
    if (values.size() < 2) {
        const int iterations = escapeLimits(f).iterations;
        *low = trap ? 0.0 : double(iterations);
        *high = trap ? 1.0 : double(iterations) + 1.0;
        return;
    }
    const auto at = [&](double q) {
        const size_t m = std::min(values.size() - 1, size_t(q * double(values.size() - 1) + 0.5));
        std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(m), values.end());
        return values[m];
    };
    *low = at(kRangeLow);
    *high = at(kRangeHigh);
    if (!(*low < *high)) *high = *low + 1.0;
}

} // namespace hamilton::render
