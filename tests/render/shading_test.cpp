// Shading's palette colour mode (material.color_mode = "palette"): each hit's albedo
// is the palette interpolated at the pixel's smooth iteration count.

#include "fractal/volume.h"
#include "render/renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

namespace hamilton::render {
namespace {

/// N + 1 palette colours (N = max_iterations), colour k = (k / N, k mod 2, 1 − k / N):
/// one per integer iteration count, so hits (counts 7.5–11 on the classic set) span
/// several segments and the clamp above N.
std::vector<Vec3d> rampPalette(int maxIterations)
{
    std::vector<Vec3d> palette;
    for (int k = 0; k <= maxIterations; ++k)
        palette.push_back({double(k) / maxIterations, double(k % 2), 1.0 - double(k) / maxIterations});
    return palette;
}

/// rampPalette interpolated at `iterations`, written out by hand: with n clamped to
/// [0, N], red n / N and blue 1 − n / N are linear; green rises from 0 to 1 over
/// [k, k + 1] for even k and falls for odd k.
Vec3d rampAt(double iterations, int maxIterations)
{
    const double n = std::clamp(iterations, 0.0, double(maxIterations));
    const int k = std::min(int(n), maxIterations - 1);
    const double f = n - k;
    return {n / maxIterations, k % 2 == 0 ? f : 1 - f, 1 - n / maxIterations};
}

/// Renders the classic set (from a 128³ volume, or in direct mode) with rampPalette
/// and ambient light only (no lights: a hit's colour is ambient · albedo), and checks
/// every hit pixel's albedo and colour against rampAt at its iterations value.
void expectPaletteAtIterations(bool fromVolume)
{
    FrameParams p; // the classic scene's defaults: c, camera
    p.volume.voxelSize = 3.0 / 128;
    p.render.width = 64;
    p.render.height = 48;
    p.render.samples = 1; // one hit per pixel: albedo = palette(iterations) exactly
    p.lights.clear();
    p.material.ambient = 0.5;
    p.material.colorMode = ColorMode::Palette;
    p.material.palette = rampPalette(p.fractal.maxIterations);
    p.material.hasPaletteRange = true; // the range rampAt is written for: [0, N]
    p.material.paletteLow = 0;
    p.material.paletteHigh = p.fractal.maxIterations;
    openvdb::initialize();
    const fractal::Volume vol = fromVolume ? fractal::buildVolume(p.fractal, p.volume) : fractal::Volume();
    const Framebuffer fb = renderFrame(p, fromVolume ? &vol : nullptr);
    int hits = 0, rising = 0, falling = 0, clamped = 0;
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x) {
            if (fb.at(Channel::A, x, y) == 0.0f) continue;
            ASSERT_EQ(fb.at(Channel::A, x, y), 1.0f);
            ++hits;
            const double n = fb.at(Channel::Iterations, x, y);
            ASSERT_GE(n, 0.0) << x << "," << y;
            const Vec3d expected = rampAt(n, p.fractal.maxIterations);
            (n >= p.fractal.maxIterations ? clamped : int(n) % 2 == 0 ? rising : falling) += 1;
            const Vec3d albedo(fb.at(Channel::AlbedoR, x, y), fb.at(Channel::AlbedoG, x, y),
                               fb.at(Channel::AlbedoB, x, y));
            const Vec3d colour(fb.at(Channel::R, x, y), fb.at(Channel::G, x, y), fb.at(Channel::B, x, y));
            const double tolerance = 1e-6; // float interpolation of values in [0, 1]
            EXPECT_NEAR(albedo.x, expected.x, tolerance) << x << "," << y << " iterations " << n;
            EXPECT_NEAR(albedo.y, expected.y, tolerance) << x << "," << y << " iterations " << n;
            EXPECT_NEAR(albedo.z, expected.z, tolerance) << x << "," << y << " iterations " << n;
            EXPECT_NEAR(colour.x, 0.5 * expected.x, tolerance) << x << "," << y << " iterations " << n;
            EXPECT_NEAR(colour.y, 0.5 * expected.y, tolerance) << x << "," << y << " iterations " << n;
            EXPECT_NEAR(colour.z, 0.5 * expected.z, tolerance) << x << "," << y << " iterations " << n;
        }
    std::printf("  %d hits: %d on rising, %d on falling segments, %d at or over N\n", hits, rising, falling,
                clamped);
    EXPECT_GT(hits, fb.width * fb.height / 10);
    // Rising and falling segments and the clamp are all exercised.
    EXPECT_GT(rising, hits / 100);
    EXPECT_GT(falling, hits / 100);
    EXPECT_GT(clamped, hits / 100);
}

TEST(Palette, DirectModeColoursByIterations) { expectPaletteAtIterations(false); }

TEST(Palette, VolumeColoursByIterations) { expectPaletteAtIterations(true); }

TEST(Palette, FlatModeIgnoresThePalette)
{
    FrameParams p;
    p.render.width = 32;
    p.render.height = 24;
    p.material.palette = rampPalette(p.fractal.maxIterations); // color_mode stays "flat"
    const Framebuffer fb = renderFrame(p, nullptr);
    int hits = 0;
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x) {
            if (fb.at(Channel::A, x, y) < 1.0f) continue;
            ++hits;
            EXPECT_FLOAT_EQ(fb.at(Channel::AlbedoR, x, y), float(p.material.albedo.x));
            EXPECT_FLOAT_EQ(fb.at(Channel::AlbedoG, x, y), float(p.material.albedo.y));
            EXPECT_FLOAT_EQ(fb.at(Channel::AlbedoB, x, y), float(p.material.albedo.z));
        }
    EXPECT_GT(hits, 0);
}

} // namespace
} // namespace hamilton::render
