// Shading (render/shading.h) against values worked by hand: a hard point or directional
// light's Lambert and Blinn-Phong terms on a known normal, lit and in shadow, the soft
// light's estimator, the sky's ambient term; then the palette color mode
// (material.color_mode = "palette"): each hit's albedo is the palette interpolated at
// the pixel's smooth iteration count.

#include "fractal/volume.h"
#include "render/accelerator.h"
#include "render/renderer.h"
#include "render/shading.h"
#include "sphere_volume.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <vector>

namespace hamilton::render {
namespace {

/// A tracer with no surface: isOccluded answers `blocked(ray)` and records every ray
/// asked, so a test decides which shadow and sky rays are blocked and sees them.
class ScriptedTracer : public Tracer {
public:
    explicit ScriptedTracer(std::function<bool(const Ray&)> blocked) : mBlocked(std::move(blocked)) {}
    Context* newContext() const override { return new Context; }
    bool intersect(Context&, const Ray&, float, float, Hit*) const override { return false; }
    bool isOccluded(Context&, const Ray& ray, float tMin, float tMax) const override
    {
        mAsked.push_back({ray, tMin, tMax});
        return mBlocked(ray);
    }
    bool isInside(Context&, const Vec3f&) const override { return false; }
    float voxelSize() const override { return 0.01f; }

    struct Asked {
        Ray ray;
        float tMin, tMax;
    };
    mutable std::vector<Asked> mAsked;

private:
    std::function<bool(const Ray&)> mBlocked;
};

/// Shades `hit` seen along `ray` with the shader of `p` on `tracer` (pixel 7, sample 0).
ShadeResult shadeOne(const FrameParams& p, const Tracer& tracer, const Hit& hit, const Ray& ray,
                     ShadeCounters* counters = nullptr)
{
    const Shader shader(p);
    std::unique_ptr<Tracer::Context> ctx(tracer.newContext());
    ShadeCounters own;
    return shader.shade(hit, ray, tracer, *ctx, 7, 0, counters ? counters : &own);
}

/// Flat albedo (0.9, 0.6, 0.3), k_d 0.8, k_s 0.3, shininess 20, ambient 0.1 (the
/// defaults, written out because the expected values below are worked from them), one
/// hard point light of color (1, 0.5, 0.25) and intensity 2 at (3, 4, 0).
FrameParams oneLight()
{
    FrameParams p;
    p.material.albedo = {0.9, 0.6, 0.3};
    p.material.diffuse = 0.8;
    p.material.specular = 0.3;
    p.material.shininess = 20;
    p.material.ambient = 0.1;
    p.lights.assign(1, LightParams{});
    p.lights[0].position = {3, 4, 0};
    p.lights[0].color = {1, 0.5, 0.25};
    p.lights[0].intensity = 2;
    return p;
}

/// The hit of every hand-worked case: the origin, normal +y.
Hit originUp()
{
    Hit h;
    h.t = 1;
    h.position = Vec3f(0, 0, 0);
    h.normal = Vec3f(0, 1, 0);
    return h;
}

void expectColor(const ShadeResult& r, double red, double green, double blue, const char* what)
{
    // The shader works in float: a few ulps of values near 1.
    const double tolerance = 1e-5;
    EXPECT_NEAR(r.color.x, red, tolerance) << what;
    EXPECT_NEAR(r.color.y, green, tolerance) << what;
    EXPECT_NEAR(r.color.z, blue, tolerance) << what;
}

TEST(Shading, HardPointLightIsLambertPlusBlinnPhong)
{
    // color = albedo · ambient + E · c · (k_d · albedo · n·l + k_s · (n·h)^20), with
    // n = (0, 1, 0) and l = (3, 4, 0) / 5 = (0.6, 0.8, 0): n·l = 0.8, E · c = (2, 1, 0.5).
    // Ambient: (0.09, 0.06, 0.03). Diffuse k_d · albedo · n·l = 0.64 · albedo
    // = (0.576, 0.384, 0.192).
    const FrameParams p = oneLight();
    const ScriptedTracer open([](const Ray&) { return false; });
    // Seen from the mirror direction v = (−0.6, 0.8, 0): h = (v + l)/|v + l| = n, so
    // (n·h)^20 = 1 and the specular term is k_s = 0.3:
    //   R 0.09 + 2 · (0.576 + 0.3) = 1.842, G 0.06 + 1 · (0.384 + 0.3) = 0.744,
    //   B 0.03 + 0.5 · (0.192 + 0.3) = 0.276.
    const Ray mirror{Vec3f(-0.6f, 0.8f, 0), Vec3f(0.6f, -0.8f, 0)};
    expectColor(shadeOne(p, open, originUp(), mirror), 1.842, 0.744, 0.276, "mirror view");
    // Seen from straight above, v = n: h = (0.6, 1.8, 0)/√3.6, n·h = 3/√10, and
    // (n·h)^20 = 0.9^10 = 0.3486784401, so the specular term is 0.10460353203:
    //   R 0.09 + 2 · 0.68060353203, G 0.06 + 0.48860353203, B 0.03 + 0.5 · 0.29660353203.
    const Ray above{Vec3f(0, 1, 0), Vec3f(0, -1, 0)};
    const ShadeResult fromAbove = shadeOne(p, open, originUp(), above);
    expectColor(fromAbove, 1.45120706406, 0.54860353203, 0.17830176602, "view along n");
    EXPECT_NEAR(fromAbove.albedo.x, 0.9, 1e-7);
    // No fall-off: the light ten times as far along l gives the same color.
    FrameParams far = p;
    far.lights[0].position = {30, 40, 0};
    expectColor(shadeOne(far, open, originUp(), above), 1.45120706406, 0.54860353203, 0.17830176602,
                 "light ten times as far");
    // A directional light travelling along −l is the same light.
    FrameParams sun = p;
    sun.lights[0].type = LightType::Directional;
    sun.lights[0].direction = {-3, -4, 0};
    expectColor(shadeOne(sun, open, originUp(), above), 1.45120706406, 0.54860353203, 0.17830176602,
                 "directional light");
}

TEST(Shading, AHardShadowLeavesTheAmbientTerm)
{
    const FrameParams p = oneLight();
    const Ray above{Vec3f(0, 1, 0), Vec3f(0, -1, 0)};
    // In shadow: only albedo · ambient = (0.09, 0.06, 0.03), after one shadow ray.
    const ScriptedTracer blocked([](const Ray&) { return true; });
    ShadeCounters counters;
    expectColor(shadeOne(p, blocked, originUp(), above, &counters), 0.09, 0.06, 0.03, "in shadow");
    EXPECT_EQ(counters.shadowRays, 1u);
    // The shadow ray: from 2 voxels (0.02) above the hit along n, towards the light,
    // ending at the light: t ≤ |light − origin| = 5 − 0.02.
    ASSERT_EQ(blocked.mAsked.size(), 1u);
    const ScriptedTracer::Asked& ray = blocked.mAsked[0];
    EXPECT_NEAR(ray.ray.origin.y, 0.02, 1e-7);
    EXPECT_NEAR(ray.ray.direction.x, 0.6, 1e-6);
    EXPECT_NEAR(ray.ray.direction.y, 0.8, 1e-6);
    EXPECT_NEAR(ray.tMax, 4.98, 1e-5);
    // Shadows off: lit however the tracer answers, and no ray traced.
    FrameParams noShadows = p;
    noShadows.render.shadows = false;
    const ScriptedTracer unasked([](const Ray&) { return true; });
    expectColor(shadeOne(noShadows, unasked, originUp(), above), 1.45120706406, 0.54860353203, 0.17830176602,
                 "shadows off");
    EXPECT_TRUE(unasked.mAsked.empty());
    // A light below the surface (n·l = −0.8) adds nothing and needs no ray.
    FrameParams below = p;
    below.lights[0].position = {3, -4, 0};
    const ScriptedTracer notAsked([](const Ray&) { return false; });
    expectColor(shadeOne(below, notAsked, originUp(), above), 0.09, 0.06, 0.03, "light below the surface");
    EXPECT_TRUE(notAsked.mAsked.empty());
}

TEST(Shading, ASphereShadowsTheFloorBelowItAndNotBeside)
{
    // A real tracer: a sphere of radius 0.5 about (0, 1, 0) and floor points (normal +y,
    // not in the volume) lit from 3 above them. Under the sphere the shadow ray from
    // (0, 0.04, 0) up to (0, 3, 0) crosses the sphere at y = 0.5: color = ambient ·
    // albedo. At x = 2 the ray up x = 2 passes 2 − 0.5 = 1.5 from the sphere: lit, with
    // n·l = 1 and, seen from above (h = n), the full specular term:
    //   R 0.09 + 2 · (0.72 + 0.3) = 2.13, G 0.06 + (0.48 + 0.3) = 0.84,
    //   B 0.03 + 0.5 · (0.24 + 0.3) = 0.30.
    const double voxel = 0.02;
    const fractal::Volume sphere = testing::sphereVolume(0.5, {0, 1, 0}, voxel);
    const Accelerator tracer(sphere.surface, nullptr);
    const Ray above{Vec3f(0, 1, 0), Vec3f(0, -1, 0)};
    FrameParams p = oneLight();
    Hit under = originUp();
    p.lights[0].position = {0, 3, 0};
    expectColor(shadeOne(p, tracer, under, above), 0.09, 0.06, 0.03, "under the sphere");
    Hit beside = originUp();
    beside.position = Vec3f(2, 0, 0);
    p.lights[0].position = {2, 3, 0};
    const Ray aboveBeside{Vec3f(2, 1, 0), Vec3f(0, -1, 0)};
    expectColor(shadeOne(p, tracer, beside, aboveBeside), 2.13, 0.84, 0.30, "beside the sphere");
}

TEST(Shading, ASoftLightFacingTheHitGivesItsIntensity)
{
    // A sphere light of radius 3 at distance 5 straight above the hit: sin θ = 0.6,
    // cos θ = 0.8. Its radiance is scaled so that an open surface facing it receives
    // the intensity: (1/(π sin²θ)) ∫_cone k_d · albedo · (n·ω) dω = k_d · albedo, since
    // ∫_cone cos dω = π sin²θ about the axis. With k_s = 0 the color is then
    // albedo · (ambient + E · c · k_d), as of a hard light overhead:
    //   R 0.9 · (0.1 + 2 · 0.8) = 1.53, G 0.6 · (0.1 + 0.8) = 0.54, B 0.3 · (0.1 + 0.4) = 0.15.
    // The estimator is (2/(1 + cos θ)) · k_d · albedo · mean_j(cos γ_j) with
    // cos γ_j = 1 − u_j (1 − cos θ), u_j the first coordinates of 64 R2 points, whose
    // mean is ½ within the sequence's discrepancy (below 0.05 for 64 points): the
    // relative error is at most (2 (1 − cos θ)/(1 + cos θ)) · 0.05 = 1.1 %.
    FrameParams p = oneLight();
    p.material.specular = 0;
    p.lights[0].position = {0, 5, 0};
    p.lights[0].radius = 3;
    p.render.shadowSamples = 64;
    const Ray above{Vec3f(0, 1, 0), Vec3f(0, -1, 0)};
    const ScriptedTracer open([](const Ray&) { return false; });
    ShadeCounters counters;
    const ShadeResult r = shadeOne(p, open, originUp(), above, &counters);
    EXPECT_EQ(counters.shadowRays, 64u);
    std::printf("  soft light: (%.5f, %.5f, %.5f) for (1.53, 0.54, 0.15)\n", r.color.x, r.color.y, r.color.z);
    EXPECT_NEAR(r.color.x, 1.53, 0.011 * 1.53);
    EXPECT_NEAR(r.color.y, 0.54, 0.011 * 0.54);
    EXPECT_NEAR(r.color.z, 0.15, 0.011 * 0.15);
    // Every direction inside the cone: within θ of the axis, so cos γ ≥ 0.8.
    for (const ScriptedTracer::Asked& a : open.mAsked) ASSERT_GE(a.ray.direction.y, 0.8f - 1e-6f);
    // Wholly occluded: the ambient term alone, (0.09, 0.06, 0.03).
    const ScriptedTracer blocked([](const Ray&) { return true; });
    expectColor(shadeOne(p, blocked, originUp(), above), 0.09, 0.06, 0.03, "soft light occluded");
}

TEST(Shading, TheSkyTermIsTheCosineWeightedSky)
{
    // The sky's radiance L(ω) = I · (g + (c − g)(1 + ω_y)/2). Over the hemisphere about a
    // unit n, ∫ (n·ω) dω = π and ∫ ω_y (n·ω) dω = 2π n_y / 3 (of ∫ ω (n·ω) dω = 2π n / 3),
    // so A = (1/π) ∫_H L (n·ω) dω = I · ((c + g)/2 + (c − g) n_y / 3).
    // With I = 0.5, c = (0.4, 0.6, 1), g = (0.3, 0.2, 0.1), no lights, albedo (0.9, 0.6, 0.3):
    //   n = +y: A = I (5c + g)/6 = (0.19166667, 0.26666667, 0.425);
    //   n = −y: A = I (c + 5g)/6 = (0.15833333, 0.13333333, 0.125);
    //   n = +x: A = I (c + g)/2  = (0.175, 0.2, 0.275); color = albedo · A.
    FrameParams p = oneLight();
    p.lights.clear();
    p.sky.intensity = 0.5;
    p.sky.color = {0.4, 0.6, 1.0};
    p.sky.hasGround = true;
    p.sky.ground = {0.3, 0.2, 0.1};
    const ScriptedTracer open([](const Ray&) { return false; });
    Hit h = originUp();
    const Ray ray{Vec3f(0, 1, 1), Vec3f(0, -0.70710678f, -0.70710678f)};
    expectColor(shadeOne(p, open, h, ray), 0.9 * 0.19166667, 0.6 * 0.26666667, 0.3 * 0.425, "sky, n = +y");
    h.normal = Vec3f(0, -1, 0);
    expectColor(shadeOne(p, open, h, ray), 0.9 * 0.15833333, 0.6 * 0.13333333, 0.3 * 0.125, "sky, n = -y");
    h.normal = Vec3f(1, 0, 0);
    expectColor(shadeOne(p, open, h, ray), 0.9 * 0.175, 0.6 * 0.2, 0.3 * 0.275, "sky, n = +x");
    // material.ambient is unused with the sky on, and sky rays that all reach the sky
    // leave the analytic term as it is (the rays estimate only what occluders hide).
    p.material.ambient = 0.7;
    p.render.ambientOcclusion = 16;
    h.normal = Vec3f(0, 1, 0);
    expectColor(shadeOne(p, open, h, ray), 0.9 * 0.19166667, 0.6 * 0.26666667, 0.3 * 0.425, "open sky rays");
    EXPECT_EQ(open.mAsked.size(), 16u);
    // A uniform sky (no ground: L = I · c everywhere) behind a wall on the +x side
    // (rays with ω_x > 0 blocked): A = I · c · (open rays)/M, the fraction of the 16
    // rays the wall leaves open, counted here.
    p.sky.hasGround = false;
    const ScriptedTracer wall([](const Ray& r) { return r.direction.x > 0; });
    const ShadeResult walled = shadeOne(p, wall, h, ray);
    ASSERT_EQ(wall.mAsked.size(), 16u);
    int open16 = 0;
    for (const ScriptedTracer::Asked& a : wall.mAsked) open16 += a.ray.direction.x <= 0;
    EXPECT_GT(open16, 0);
    EXPECT_LT(open16, 16);
    const double fraction = open16 / 16.0;
    expectColor(walled, 0.9 * 0.5 * 0.4 * fraction, 0.6 * 0.5 * 0.6 * fraction, 0.3 * 0.5 * 1.0 * fraction,
                 "uniform sky behind a wall");
}

/// N + 1 palette colors (N = max_iterations), color k = (k / N, k mod 2, 1 − k / N):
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
/// and ambient light only (no lights: a hit's color is ambient · albedo), and checks
/// every hit pixel's albedo and color against rampAt at its iterations value.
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
            const Vec3d color(fb.at(Channel::R, x, y), fb.at(Channel::G, x, y), fb.at(Channel::B, x, y));
            const double tolerance = 1e-6; // float interpolation of values in [0, 1]
            EXPECT_NEAR(albedo.x, expected.x, tolerance) << x << "," << y << " iterations " << n;
            EXPECT_NEAR(albedo.y, expected.y, tolerance) << x << "," << y << " iterations " << n;
            EXPECT_NEAR(albedo.z, expected.z, tolerance) << x << "," << y << " iterations " << n;
            EXPECT_NEAR(color.x, 0.5 * expected.x, tolerance) << x << "," << y << " iterations " << n;
            EXPECT_NEAR(color.y, 0.5 * expected.y, tolerance) << x << "," << y << " iterations " << n;
            EXPECT_NEAR(color.z, 0.5 * expected.z, tolerance) << x << "," << y << " iterations " << n;
        }
    std::printf("  %d hits: %d on rising, %d on falling segments, %d at or over N\n", hits, rising, falling,
                clamped);
    EXPECT_GT(hits, fb.width * fb.height / 10);
    // Rising and falling segments and the clamp are all exercised.
    EXPECT_GT(rising, hits / 100);
    EXPECT_GT(falling, hits / 100);
    EXPECT_GT(clamped, hits / 100);
}

TEST(Palette, DirectModeColorsByIterations) { expectPaletteAtIterations(false); }

TEST(Palette, VolumeColorsByIterations) { expectPaletteAtIterations(true); }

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
