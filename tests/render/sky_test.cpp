// The sky ([sky]: intensity, color, ground) against its analytic cosine-weighted
// irradiance: on a lone sphere (nothing occludes a convex surface's sky) and at a floor
// point under a sphere (the sky the sphere hides, with the two-tone gradient).

#include "analytic_tracer.h"
#include "fractal/volume.h"
#include "render/renderer.h"
#include "render/shading.h"
#include "sphere_volume.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace hamilton::render {
namespace {

const Vec3d kUp(0.4, 0.6, 1.0), kDown(0.3, 0.2, 0.1);

/// (1/π) ∫_H L(ω) (n·ω) dω for L = I (g + (c − g)(1 + ω_y)/2): with ∫_H (n·ω) dω = π and
/// ∫_H ω_y (n·ω) dω = 2π n_y / 3, I ((c + g)/2 + (c − g) n_y / 3).
Vec3d openSky(double intensity, double ny) { return ((kUp + kDown) * 0.5 + (kUp - kDown) * (ny / 3)) * intensity; }

TEST(Sky, LoneSphereReceivesTheAnalyticIrradiance)
{
    // No lights; every hit pixel's color is albedo · openSky(n_y) with n its normal AOV
    // (one sample per pixel: the hit's own normal) and the albedo its AOV. The sky rays
    // (8 per hit) must find nothing: a convex surface does not occlude its own
    // hemisphere. render.refine is off: it refines hits on the scene's fractal (the
    // default Julia set), which is not this volume; on, it moved 11 of the 812 hits onto
    // the Julia set's surface where it crosses the sphere's, with that surface's normal,
    // and their sky rays then met the sphere (the "false occlusions" of issue 15). So
    // every hit is exact (float arithmetic on values below 2: 1e-5), and the old AO rays
    // see no occlusion either.
    const double voxel = 0.02;
    const fractal::Volume vol = testing::sphereVolume(1.0, {0, 0, 0}, voxel);
    FrameParams p;
    p.camera.position = {0.3, 1.2, -3.0};
    p.render.width = 48;
    p.render.height = 36;
    p.volume.voxelSize = voxel;
    p.lights.clear();
    p.material.albedo = {0.9, 0.5, 0.25};
    p.sky.intensity = 0.8;
    p.sky.color = kUp;
    p.sky.hasGround = true;
    p.sky.ground = kDown;
    p.render.ambientOcclusion = 8;
    p.render.aoDistance = 10;
    p.render.refine = false; // the volume is not the fractal's (see above)
    RenderStats stats;
    const Framebuffer fb = renderFrame(p, &vol, {}, &stats);
    int hits = 0, exact = 0;
    double minNy = 1, maxNy = -1;
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x) {
            if (fb.at(Channel::A, x, y) < 1) continue;
            ++hits;
            const double ny = fb.at(Channel::NY, x, y);
            minNy = std::min(minNy, ny);
            maxNy = std::max(maxNy, ny);
            const Vec3d albedo(fb.at(Channel::AlbedoR, x, y), fb.at(Channel::AlbedoG, x, y),
                               fb.at(Channel::AlbedoB, x, y));
            const Vec3d e = openSky(p.sky.intensity, ny) * albedo;
            const Vec3d got(fb.at(Channel::R, x, y), fb.at(Channel::G, x, y), fb.at(Channel::B, x, y));
            bool isExact = true;
            for (int c = 0; c < 3; ++c) {
                EXPECT_LE(got[c], e[c] + 1e-5) << x << "," << y;
                isExact = isExact && std::fabs(got[c] - e[c]) <= 1e-5;
            }
            exact += isExact;
        }
    // The old AO rays on the same hits: how many see any occlusion.
    p.sky.intensity = 0;
    p.material.ambient = 1;
    const Framebuffer ao = renderFrame(p, &vol);
    int aoOccluded = 0;
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x)
            if (ao.at(Channel::A, x, y) == 1 && ao.at(Channel::R, x, y) < ao.at(Channel::AlbedoR, x, y) - 1e-6f)
                ++aoOccluded;
    std::printf("  %d hits, %d exact; with the old AO rays %d hits see an occlusion\n", hits, exact, aoOccluded);
    EXPECT_EQ(exact, hits);
    EXPECT_EQ(aoOccluded, 0);
    EXPECT_GT(hits, 200);
    EXPECT_LT(minNy, -0.5); // both tones seen
    EXPECT_GT(maxNy, 0.5);
    EXPECT_EQ(stats.aoRays, std::size_t(hits) * 8u); // the AO rays are the sky's visibility
}

TEST(Sky, UniformSkyOnAnOpenSurfaceIsTheOldAmbient)
{
    // A uniform sky of intensity a (no ground) on an unoccluded surface gives
    // albedo · a, what material.ambient = a gave.
    FrameParams p;
    p.lights.clear();
    p.sky.intensity = 0.25;
    const Shader sky(p);
    p.sky.intensity = 0;
    p.material.ambient = 0.25;
    const Shader ambient(p);
    const testing::SphereTracer tracer({});
    std::unique_ptr<Tracer::Context> ctx(tracer.newContext());
    Hit hit;
    hit.normal = Vec3f(normalize(Vec3d(0.3, -0.5, 0.8)));
    const Ray view{{0, 0, -1}, {0, 0, 1}};
    const Vec3f a = sky.shade(hit, view, tracer, *ctx, 0, 0, nullptr).color;
    const Vec3f b = ambient.shade(hit, view, tracer, *ctx, 0, 0, nullptr).color;
    EXPECT_NEAR(a.x, b.x, 1e-7);
    EXPECT_NEAR(a.y, b.y, 1e-7);
    EXPECT_NEAR(a.z, b.z, 1e-7);
}

TEST(Sky, SphereOverAFloorPointHidesItsCap)
{
    // A floor point (n = +y) under a sphere of radius r at height h: the sphere covers the
    // cap of half-angle α, sin α = r / h' (h' = h less the rays' offset), about +y, where
    // ω_y = cos θ. It hides (1/π) ∫_cap L cos θ dω =
    //   I ((c + g)/2 sin²α + (c − g)/2 · (2/3)(1 − cos³α)),
    // using (1/π) ∫_cap cos θ dω = sin²α and (1/π) ∫_cap cos²θ dω = (2/3)(1 − cos³α).
    // Each ray's hidden radiance lies in [0, max L]: σ ≤ max L / 2 / √rays; 4σ.
    const double r = 0.3, h = 0.6, intensity = 1.0;
    FrameParams p;
    p.lights.clear();
    p.material.albedo = {1, 1, 1};
    p.sky.intensity = intensity;
    p.sky.color = kUp;
    p.sky.hasGround = true;
    p.sky.ground = kDown;
    p.render.ambientOcclusion = 16;
    p.render.aoDistance = 10;
    const Shader shader(p);
    const testing::SphereTracer tracer({testing::Sphere{Vec3d(0, h, 0), r}});
    std::unique_ptr<Tracer::Context> ctx(tracer.newContext());
    Hit hit;
    hit.normal = {0, 1, 0};
    const Ray view{{0, 1, -1}, Vec3f(normalize(Vec3d(0, -1, 1)))};
    const int pixels = 512, samples = 2;
    Vec3d sum(0, 0, 0);
    for (int i = 0; i < pixels; ++i)
        for (int k = 0; k < samples; ++k) sum += Vec3d(shader.shade(hit, view, tracer, *ctx, std::uint64_t(i), k, nullptr).color);
    const Vec3d mean = sum / double(pixels * samples);
    const double hp = h - 2 * tracer.voxelSize();
    const double sa = r / hp, ca = std::sqrt(1 - sa * sa);
    const Vec3d hidden = ((kUp + kDown) * 0.5 * (sa * sa) + (kUp - kDown) * 0.5 * (2.0 / 3.0 * (1 - ca * ca * ca))) * intensity;
    const Vec3d expected = openSky(intensity, 1.0) - hidden;
    const double sigma = 1.0 / 2 / std::sqrt(double(pixels) * samples * 16);
    EXPECT_NEAR(mean.x, expected.x, 4 * sigma);
    EXPECT_NEAR(mean.y, expected.y, 4 * sigma);
    EXPECT_NEAR(mean.z, expected.z, 4 * sigma);
    std::printf("  floor under a sphere: %.5f %.5f %.5f, analytic %.5f %.5f %.5f (σ %.2g)\n", mean.x, mean.y,
                mean.z, expected.x, expected.y, expected.z, sigma);
}

} // namespace
} // namespace hamilton::render
