// Coloring (render/color.h): the continuity of the `iterations` layer along the
// surface, palette ranges, the default range from a volume, orbit traps.

#include "core/scene.h"
#include "fractal/volume.h"
#include "render/color.h"
#include "render/renderer.h"
#include "util/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <fstream>
#include <limits>
#include <string>

namespace hamilton::render {
namespace {

/// A view of the three channels the jump count reads.
struct Channels {
    int width, height;
    std::function<float(Channel, int, int)> at;
};

/// The fraction of pairs of horizontally or vertically adjacent pixels, both wholly
/// hit (A = 1) and on one sheet of the surface, whose iterations values differ by
/// more than 0.5. One sheet: depths within `sheet` pixel footprints (the footprint at
/// depth Z is Z · 2 tan(fov/2) / H); a larger step is an occluding edge or a fold seen
/// edge-on, where the value may jump. `sheet` = ∞ counts every pair.
double jumpFraction(const Channels& fb, double fovDegrees, double sheet, int* pairsOut = nullptr)
{
    int pairs = 0, jumps = 0;
    const double perPixel = 2.0 * std::tan(0.5 * fovDegrees * M_PI / 180.0) / fb.height;
    const auto hit = [&](int x, int y) { return fb.at(Channel::A, x, y) == 1.0f; };
    const auto pair = [&](int x, int y, int u, int v) {
        if (!hit(u, v)) return;
        const double z = fb.at(Channel::Z, x, y), w = fb.at(Channel::Z, u, v);
        if (!(std::fabs(z - w) <= sheet * perPixel * std::min(z, w))) return;
        ++pairs;
        jumps += std::fabs(fb.at(Channel::Iterations, x, y) - fb.at(Channel::Iterations, u, v)) > 0.5f;
    };
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x) {
            if (!hit(x, y)) continue;
            if (x + 1 < fb.width) pair(x, y, x + 1, y);
            if (y + 1 < fb.height) pair(x, y, x, y + 1);
        }
    if (pairsOut) *pairsOut = pairs;
    return pairs ? double(jumps) / pairs : 0.0;
}

Channels channelsOf(const Framebuffer& fb)
{
    return {fb.width, fb.height, [&fb](Channel c, int x, int y) { return fb.at(c, x, y); }};
}

FrameParams classicAt(int width, int height)
{
    const Scene scene = loadScene(std::string(HAMILTON_SOURCE_DIR) + "/scenes/classic.toml");
    FrameParams p = evaluateFrame(scene, 1);
    p.render.width = width;
    p.render.height = height;
    return p;
}

TEST(Iterations, ContinuousAlongTheSurfaceOfTheClassicSet)
{
    openvdb::initialize();
    FrameParams p = classicAt(640, 360);
    const fractal::Volume vol = fractal::buildVolume(p.fractal, p.volume);
    const double inf = std::numeric_limits<double>::infinity();
    p.render.refine = false;
    const Framebuffer plain = renderFrame(p, &vol);
    p.render.refine = true;
    const Framebuffer refined = renderFrame(p, &vol);
    const Framebuffer direct = renderFrame(p, nullptr);
    const double fov = p.camera.fov;
    for (const double sheet : {inf, 4.0}) {
        int pairs = 0;
        const double a = jumpFraction(channelsOf(plain), fov, sheet, &pairs);
        const double b = jumpFraction(channelsOf(refined), fov, sheet);
        const double c = jumpFraction(channelsOf(direct), fov, sheet);
        std::printf("jumps > 0.5 (depth step <= %g footprints): volume %.4f, refined %.4f, direct %.4f (%d pairs)\n",
                    sheet, a, b, c, pairs);
        if (sheet == inf) continue;
        // Measured before the fix (interior count N, background 0 in the gather):
        // 0.0107, 0.0985, 0.0969; after: 0.0051, 0.0113, 0.0097. What remains are
        // steep but continuous counts near the creases (μ ≈ −log₂ d changes by 1 where
        // d halves) and folds seen at grazing angles; the bounds are twice that.
        EXPECT_LT(a, 0.01) << "volume path";
        EXPECT_LT(b, 0.02) << "refined";
        EXPECT_LT(c, 0.02) << "direct mode";
    }
}

/// Red, green, blue over [8, 10]: red at 8, green at 9, blue at 10, linear between.
FrameParams threeColorPalette()
{
    FrameParams p;
    p.material.colorMode = ColorMode::Palette;
    p.material.palette = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    p.material.hasPaletteRange = true;
    p.material.paletteLow = 8;
    p.material.paletteHigh = 10;
    return p;
}

void expectColor(const Vec3f& got, const Vec3f& expected, const char* what)
{
    EXPECT_FLOAT_EQ(got.x, expected.x) << what;
    EXPECT_FLOAT_EQ(got.y, expected.y) << what;
    EXPECT_FLOAT_EQ(got.z, expected.z) << what;
}

TEST(Palette, RangeMapsTheEndsAndSegmentsExactly)
{
    const Coloring c(threeColorPalette());
    // u = clamp((v − 8) / 2, 0, 1) · 2: v = 8 → u = 0, 9 → 1, 9.5 → 1.5, 10 → 2.
    expectColor(c.paletteAt(8.0f), {1, 0, 0}, "lo");
    expectColor(c.paletteAt(9.0f), {0, 1, 0}, "middle");
    expectColor(c.paletteAt(8.5f), {0.5f, 0.5f, 0}, "first segment");
    expectColor(c.paletteAt(9.5f), {0, 0.5f, 0.5f}, "second segment");
    expectColor(c.paletteAt(9.75f), {0, 0.25f, 0.75f}, "second segment, 3/4");
    expectColor(c.paletteAt(10.0f), {0, 0, 1}, "hi");
    expectColor(c.paletteAt(3.0f), {1, 0, 0}, "below lo: clamped");
    expectColor(c.paletteAt(11.0f), {0, 0, 1}, "above hi: clamped");
    Hit hit;
    hit.iterations = 8.5f;
    expectColor(c.albedoAt(hit), {0.5f, 0.5f, 0}, "a hit's iterations");
}

TEST(Palette, OneColorIsConstantAndFlatModeIgnoresThePalette)
{
    FrameParams p = threeColorPalette();
    p.material.palette = {{0.2, 0.4, 0.6}};
    expectColor(Coloring(p).paletteAt(1.0f), {0.2f, 0.4f, 0.6f}, "one color");
    p.material.colorMode = ColorMode::Flat;
    Hit hit;
    hit.iterations = 9;
    expectColor(Coloring(p).albedoAt(hit), Vec3f(p.material.albedo), "flat");
}

TEST(Palette, DefaultRangeIsTheVolumesOwn)
{
    openvdb::initialize();
    FrameParams p = threeColorPalette();
    p.material.hasPaletteRange = false;
    p.volume.voxelSize = 3.0 / 64;
    const fractal::Volume vol = fractal::buildVolume(p.fractal, p.volume);
    ASSERT_FALSE(vol.iterationsRange.isEmpty());
    const FrameParams resolved = withVolumeRanges(p, &vol);
    EXPECT_TRUE(resolved.material.hasPaletteRange);
    EXPECT_EQ(resolved.material.paletteLow, vol.iterationsRange.low);
    EXPECT_EQ(resolved.material.paletteHigh, vol.iterationsRange.high);
    const Coloring c(resolved);
    expectColor(c.paletteAt(float(vol.iterationsRange.low)), {1, 0, 0}, "the volume's lo");
    expectColor(c.paletteAt(float(vol.iterationsRange.high)), {0, 0, 1}, "the volume's hi");
    // A range in the scene wins over the volume's.
    EXPECT_EQ(withVolumeRanges(threeColorPalette(), &vol).material.paletteLow, 8.0);
    // Without a volume (direct mode) the probe's range lies within the volume's
    // values: smooth counts of points near the surface, at most N + 1.
    double lo = 0, hi = 0;
    probeRange(p, &lo, &hi);
    EXPECT_LT(lo, hi);
    EXPECT_GE(lo, 1.0);
    EXPECT_LE(hi, p.fractal.maxIterations + 1.0);
}

TEST(OrbitTrapColor, ThePaletteOverTheTrapDistanceAtTheHit)
{
    // c = 0, trap point 0: the orbit of a point of radius r < 1 is r², r⁴, …, r^(2^N),
    // so the trap is r^(2^N); with N = 2 at r = 0.8: 0.8⁴ = 0.4096. Over [0, 1] with
    // black → white, the albedo is 0.4096 grey.
    FrameParams p;
    p.fractal.c = Quatd(0, 0, 0, 0);
    p.fractal.maxIterations = 2;
    p.material.colorMode = ColorMode::OrbitTrap;
    p.material.palette = {{0, 0, 0}, {1, 1, 1}};
    p.material.hasPaletteRange = true;
    p.material.paletteLow = 0;
    p.material.paletteHigh = 1;
    const Coloring c(p);
    EXPECT_NEAR(c.orbitTrapAt({0.8, 0, 0}), 0.4096, 1e-15);
    Hit hit;
    hit.position = {0, 0.8f, 0}; // the orbit of 0.8 i: −0.64, 0.4096
    const Vec3f a = c.albedoAt(hit);
    EXPECT_NEAR(a.x, 0.4096, 1e-6);
    EXPECT_NEAR(a.y, 0.4096, 1e-6);
    // The plane Re z = 0 (normal (1, 0, 0, 0)) at 0.8 i: |−0.64|, |0.4096|: 0.4096 too;
    // at 0.5 + 0.5 i: z₁ = (0.25 − 0.25) + 0.5 i, Re z₁ = 0, the minimum 0.
    p.material.trapShape = TrapShape::Plane;
    EXPECT_NEAR(Coloring(p).orbitTrapAt({0, 0.8, 0}), 0.4096, 1e-15);
    EXPECT_EQ(Coloring(p).orbitTrapAt({0.5, 0.5, 0}), 0.0);
}

/// The message of loading `text` as a scene file.
std::string loadError(const std::string& text)
{
    const std::filesystem::path path = std::filesystem::temp_directory_path() / "hamilton_color_empty.toml";
    std::ofstream(path) << text;
    try {
        loadScene(path.string());
    } catch (const SceneError& e) {
        std::filesystem::remove(path);
        return e.what();
    }
    std::filesystem::remove(path);
    return "no error";
}

TEST(Palette, EmptyPaletteIsAnErrorAtItsLocation)
{
    const std::string path = (std::filesystem::temp_directory_path() / "hamilton_color_empty.toml").string();
    EXPECT_EQ(loadError("[material]\ncolor_mode = \"palette\"\npalette = []\n"),
              path + ":3:11: material.palette: color_mode \"palette\" needs at least one color, got an empty "
                     "palette");
    // No palette key: the color mode is to blame.
    EXPECT_EQ(loadError("[material]\ncolor_mode = \"orbit_trap\"\n"),
              path + ":2:14: material.palette: color_mode \"orbit_trap\" needs at least one color, got an "
                     "empty palette");
    EXPECT_EQ(loadError("[material]\npalette_range = [2, 1]\n"),
              path + ":2:17: material.palette_range: expected lo < hi, got [2.0, 1.0]");
}

} // namespace
} // namespace hamilton::render
