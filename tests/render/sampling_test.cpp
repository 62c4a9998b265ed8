// Film and sampling: the Blackman–Harris filter's sampling, adaptive sampling against
// uniform sampling, exposure, thread-count determinism with every new feature on, and
// the range errors of the new parameters.

#include "core/scene.h"
#include "util/error.h"
#include "util/parallel.h"
#include "fractal/volume.h"
#include "render/renderer.h"
#include "render/sampling.h"
#include "render_threads.h"
#include "sphere_volume.h"

#include <openvdb/tools/Composite.h>
#include <openvdb/tools/MeshToVolume.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace hamilton::render {
namespace {

constexpr double kVoxel = 0.02;

double blackmanHarris(double x) // x in pixels from the centre, width 1.5
{
    const double t = x / 1.5 + 0.5, tau = 2 * M_PI;
    if (t < 0 || t > 1) return 0;
    return 0.35875 - 0.48829 * std::cos(tau * t) + 0.14128 * std::cos(2 * tau * t) - 0.01168 * std::cos(3 * tau * t);
}

TEST(Filter, BlackmanHarrisSamplesFollowTheFilter)
{
    // Offsets of u = (i + ½)/N: their histogram is the filter's CDF inverted; check the
    // CDF at each offset by quadrature (midpoint rule, 20000 cells) and the variance.
    const int n = 2000;
    double var = 0;
    for (int i = 0; i < n; ++i) {
        const float u = (float(i) + 0.5f) / float(n);
        const double x = blackmanHarrisOffset(u) - 0.5;
        ASSERT_GE(x, -0.75);
        ASSERT_LE(x, 0.75);
        var += x * x / n;
        if (i % 97 == 0) {
            double cdf = 0, total = 0;
            const int m = 20000;
            for (int k = 0; k < m; ++k) {
                const double xk = -0.75 + (k + 0.5) * 1.5 / m, w = blackmanHarris(xk);
                total += w;
                if (xk < x) cdf += w;
            }
            EXPECT_NEAR(cdf / total, u, 2e-4) << "u " << u;
        }
    }
    double m2 = 0, m0 = 0;
    for (int k = 0; k < 20000; ++k) {
        const double xk = -0.75 + (k + 0.5) * 1.5 / 20000;
        m2 += xk * xk * blackmanHarris(xk);
        m0 += blackmanHarris(xk);
    }
    EXPECT_NEAR(var, m2 / m0, 1e-4);
    EXPECT_FLOAT_EQ(blackmanHarrisOffset(0.5f), 0.5f); // symmetric about the centre
}

TEST(Filter, BlackmanHarrisTableMatchesTheNewtonSolution)
{
    // The tabulated inverse (Hermite between 1025 nodes, Newton in the 16 end intervals)
    // against F⁻¹ solved from scratch to 1e-13 for 200001 values of u: within the
    // float rounding of the result (offsets below 1.25: 2^-23 · 1.25 ≈ 1.5e-7) plus the
    // table's 1e-8 in t (1.5e-8 pixel) and Newton's 1e-7 stop in the end intervals.
    double worst = 0;
    for (int i = 0; i <= 200000; ++i) {
        const float u = std::min(float(i) / 200000.0f, 0.99999994f);
        const double t = detail::blackmanHarrisSolve(double(u), double(u), 0.0, 1.0, 1e-13);
        const double exact = 0.5 + (t - 0.5) * double(kBlackmanHarrisWidth);
        worst = std::max(worst, std::fabs(double(blackmanHarrisOffset(u)) - exact));
    }
    std::printf("  largest |table - Newton| = %.3g pixel\n", worst);
    EXPECT_LT(worst, 4e-7);
}

TEST(Sampling, R2PointsAreEquidistributed)
{
    // A Kronecker sequence's discrepancy is O(log N / N): every cell of an 8 × 8 grid
    // holds 1024/64 = 16 ± 3 of the first 1024 points (whatever the shift).
    int cells[64] = {};
    for (std::uint32_t i = 0; i < 1024; ++i) {
        float u, v;
        r2Point(i, 0.37f, 0.81f, &u, &v);
        ASSERT_LT(u, 1.0f);
        ASSERT_LT(v, 1.0f);
        ++cells[int(u * 8) * 8 + int(v * 8)];
    }
    for (int c : cells) {
        EXPECT_GE(c, 13);
        EXPECT_LE(c, 19);
    }
}

TEST(Sampling, EveryPowerOfTwoRunOfAPixelsSamplesIsANet)
{
    // The (0, 2)-sequence property that adaptive doubling relies on: for every m ≤ 10,
    // the first 2^m samples put exactly one point in each of the 2^m elementary
    // intervals of every shape 2^a × 2^(m−a) — and sample 0 is the pixel centre. Random
    // points fail this from m = 2 on (four points in four quadrants: probability 3/32).
    for (const std::uint64_t scramble : {std::uint64_t(0), std::uint64_t(0x123456789abcdefull), pixelScramble(7, 4242)}) {
        float u0, v0;
        pixelSamplePoint(scramble, 0, &u0, &v0);
        EXPECT_EQ(u0, 0.5f);
        EXPECT_EQ(v0, 0.5f);
        for (int m = 0; m <= 10; ++m) {
            const int n = 1 << m;
            std::vector<float> u(static_cast<std::size_t>(n)), v(static_cast<std::size_t>(n));
            for (int k = 0; k < n; ++k) {
                pixelSamplePoint(scramble, std::uint32_t(k), &u[std::size_t(k)], &v[std::size_t(k)]);
                ASSERT_GE(u[std::size_t(k)], 0.0f);
                ASSERT_LT(u[std::size_t(k)], 1.0f);
                ASSERT_GE(v[std::size_t(k)], 0.0f);
                ASSERT_LT(v[std::size_t(k)], 1.0f);
            }
            for (int a = 0; a <= m; ++a) {
                const int cols = 1 << a, rows = 1 << (m - a);
                std::vector<int> cells(static_cast<std::size_t>(n), 0);
                for (int k = 0; k < n; ++k)
                    ++cells[std::size_t(int(u[std::size_t(k)] * float(cols)) * rows + int(v[std::size_t(k)] * float(rows)))];
                EXPECT_EQ(*std::max_element(cells.begin(), cells.end()), 1)
                    << "scramble " << scramble << ", 2^" << m << " samples in " << cols << " x " << rows;
            }
        }
    }
    // Neighbouring pixels' patterns differ (the scramble decorrelates them).
    float a, b, c, d;
    pixelSamplePoint(pixelScramble(1, 10), 1, &a, &b);
    pixelSamplePoint(pixelScramble(1, 11), 1, &c, &d);
    EXPECT_TRUE(a != c || b != d);
}

/// A sphere over a floor, soft light, sky: every new feature has something to do.
FrameParams featureScene()
{
    FrameParams p;
    p.frame = 3;
    p.camera.position = {0.3, 0.8, -3.0};
    p.camera.fov = 40;
    p.render.width = 40;
    p.render.height = 30;
    p.volume.voxelSize = kVoxel;
    p.lights[0].radius = 0.8;
    p.lights.push_back(LightParams{});
    p.lights[1].type = LightType::Directional;
    p.lights[1].direction = {1, -2, 0.5};
    p.lights[1].angle = 8;
    p.lights[1].intensity = 0.3;
    p.sky.intensity = 0.3;
    p.sky.hasGround = true;
    p.sky.ground = {0.2, 0.15, 0.1};
    p.render.ambientOcclusion = 4;
    p.render.aoDistance = 1.0;
    p.render.shadowSamples = 2;
    return p;
}

/// A sphere of radius 0.7 resting on a floor slab (the top face y = −0.7).
fractal::Volume sphereAndFloor()
{
    fractal::Volume vol = testing::sphereVolume(0.7, {0, 0, 0}, kVoxel);
    auto xform = openvdb::math::Transform::createLinearTransform(kVoxel);
    auto floor = openvdb::tools::createLevelSetBox<openvdb::FloatGrid>(
        openvdb::BBoxd(openvdb::Vec3d(-2, -1.0, -2), openvdb::Vec3d(2, -0.7, 2)), *xform, 3.0);
    openvdb::tools::csgUnion(*vol.surface, *floor);
    return vol;
}

double rmse(const Framebuffer& a, const Framebuffer& b)
{
    double s = 0;
    for (Channel c : {Channel::R, Channel::G, Channel::B})
        for (std::size_t i = 0; i < a.pixelCount(); ++i) {
            const double d = double(a.plane(c)[i]) - double(b.plane(c)[i]);
            s += d * d;
        }
    return std::sqrt(s / (3.0 * double(a.pixelCount())));
}

TEST(Adaptive, ConvergesToTheUniformImage)
{
    // Uniform 256 spp against adaptive (4 spp, up to 256, threshold 0.002): both estimate
    // the same pixel integrals, so they agree to the noise of the two renders; the
    // adaptive one spends fewer primary rays. Soft shadows and the sky make noise.
    const fractal::Volume vol = sphereAndFloor();
    FrameParams p = featureScene();
    p.render.samples = 256;
    RenderStats uniformStats, adaptiveStats;
    const Framebuffer uniform = renderFrame(p, &vol, {}, &uniformStats);
    p.render.samples = 4;
    p.render.adaptiveThreshold = 0.002;
    p.render.maxSamples = 256;
    const Framebuffer adaptive = renderFrame(p, &vol, {}, &adaptiveStats);
    p.render.adaptiveThreshold = 0;
    const Framebuffer four = renderFrame(p, &vol);
    const double eAdaptive = rmse(uniform, adaptive), eFour = rmse(uniform, four);
    std::printf("  RMSE vs 256 spp: adaptive %.5f (%zu rays), 4 spp %.5f; uniform %zu rays\n", eAdaptive,
                adaptiveStats.primaryRays, eFour, uniformStats.primaryRays);
    // A pixel stops when its error estimate is below 0.002; edge pixels reach 256 spp.
    EXPECT_LT(eAdaptive, 0.004);
    EXPECT_LT(eAdaptive, 0.5 * eFour);
    // Soft shadows and sky noise cover most of this small frame; flat pixels still stop.
    EXPECT_LT(adaptiveStats.primaryRays, uniformStats.primaryRays * 3 / 4);
    EXPECT_GT(adaptiveStats.primaryRays, 4 * uniform.pixelCount());
}

TEST(Determinism, OneThreadAndSevenThreadsWithEveryFeature)
{
    // One thread against seven, more than a small runner has cores: a different split
    // of the tiles wherever it runs (render_threads.h runs the seven in an arena of seven).
    const fractal::Volume vol = sphereAndFloor();
    FrameParams p = featureScene();
    p.render.samples = 2;
    p.render.adaptiveThreshold = 0.01;
    p.render.maxSamples = 16;
    p.render.filter = PixelFilter::BlackmanHarris;
    p.render.exposure = 0.5;
    p.camera.aperture = 0.05;
    p.camera.focusDistance = 2.5;
    // The sphere and floor are no Julia set: refinement against the fractal's estimate
    // would find no root near their hits. Refined hits come below, on a Julia volume.
    p.render.refine = false;
    const auto render = [&](int threads, const fractal::Volume* volume) {
        return testing::renderOnThreads(p, volume, threads);
    };
    EXPECT_TRUE(render(1, &vol).isIdentical(render(7, &vol)));
    // Refined hits (render.refine on a volume of p.fractal, the classic set) and the
    // direct mode, in a smaller frame: the analytic estimate is slow.
    p.render.width = 24;
    p.render.height = 18;
    p.volume.voxelSize = 3.0 / 64;
    openvdb::initialize();
    const fractal::Volume julia = fractal::buildVolume(p.fractal, p.volume);
    const Framebuffer unrefined = render(1, &julia);
    p.render.refine = true;
    const Framebuffer refined = render(1, &julia);
    EXPECT_TRUE(refined.isIdentical(render(7, &julia)));
    // Refinement moved hits (else the comparison above covered none): the depth of a
    // hit pixel changes where refinement found the analytic root within ±2 voxels.
    int hits = 0, moved = 0;
    for (std::size_t i = 0; i < refined.pixelCount(); ++i) {
        if (refined.plane(Channel::A)[i] < 1.0f || unrefined.plane(Channel::A)[i] < 1.0f) continue;
        ++hits;
        moved += refined.plane(Channel::Z)[i] != unrefined.plane(Channel::Z)[i];
    }
    std::printf("  %d hit pixels, %d moved by refinement\n", hits, moved);
    EXPECT_GT(hits, 24 * 18 / 10);
    EXPECT_GT(moved, hits / 2);
    EXPECT_TRUE(render(1, nullptr).isIdentical(render(7, nullptr)));
}

TEST(Exposure, ScalesTheBeautyOnly)
{
    const fractal::Volume vol = sphereAndFloor();
    FrameParams p = featureScene();
    const Framebuffer a = renderFrame(p, &vol);
    p.render.exposure = 1.5;
    const Framebuffer b = renderFrame(p, &vol);
    const float scale = std::exp2(1.5f);
    for (std::size_t i = 0; i < a.pixelCount(); ++i) {
        for (Channel c : {Channel::R, Channel::G, Channel::B})
            ASSERT_NEAR(b.plane(c)[i], a.plane(c)[i] * scale, 1e-6f * (1 + a.plane(c)[i]));
        for (int c = int(Channel::A); c < kFrameChannelCount; ++c) ASSERT_EQ(a.planes[c][i], b.planes[c][i]);
    }
}

std::string errorOf(const std::string& text)
{
    try {
        parseScene(text, "scene.toml", {});
    } catch (const SceneError& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(NewParameters, RangeErrorsAreLocated)
{
    // The bounds print as the value does: an integer value shows them as integers.
    EXPECT_EQ(errorOf("[[light]]\nradius = -1\n"),
              "scene.toml:2:10: light[0].radius: expected a value in [0, 1000000], got -1");
    EXPECT_EQ(errorOf("[[light]]\ntype = \"directional\"\nangle = 91\n"),
              "scene.toml:3:9: light[0].angle: expected a value in [0, 90], got 91");
    EXPECT_EQ(errorOf("[sky]\nintensity = -0.5\n"),
              "scene.toml:2:13: sky.intensity: expected a value in [0.0, 1e+06], got -0.5");
    EXPECT_EQ(errorOf("[sky]\nground = [1, -1, 0]\n"),
              "scene.toml:2:14: sky.ground: expected a value in [0, 1000000], got -1");
    EXPECT_EQ(errorOf("[camera]\naperture = -0.1\n"),
              "scene.toml:2:12: camera.aperture: expected a value in [0.0, 1e+06], got -0.1");
    EXPECT_EQ(errorOf("[camera]\nfocus_distance = -2\n"),
              "scene.toml:2:18: camera.focus_distance: expected a value in [0, 1000000], got -2");
    EXPECT_EQ(errorOf("[render]\nshadow_samples = 0\n"),
              "scene.toml:2:18: render.shadow_samples: expected a value in [1, 1024], got 0");
    EXPECT_EQ(errorOf("[render]\nexposure = 65\n"),
              "scene.toml:2:12: render.exposure: expected a value in [-64, 64], got 65");
    EXPECT_EQ(errorOf("[render]\nadaptive_threshold = -1\n"),
              "scene.toml:2:22: render.adaptive_threshold: expected a value in [0, 1000000], got -1");
    EXPECT_EQ(errorOf("[render]\nmax_samples = 0\n"),
              "scene.toml:2:15: render.max_samples: expected a value in [1, 65536], got 0");
    EXPECT_EQ(errorOf("[render]\nfilter = \"gauss\"\n"),
              "scene.toml:2:10: render.filter: expected one of \"box\", \"blackman-harris\", got \"gauss\"");
    EXPECT_EQ(errorOf("[sky]\nintensty = 1\n").substr(0, 40), "scene.toml:2:1: unknown key 'intensty' i");
}

/// The message of the ValueError renderFrame(p, nullptr) throws; "(no error)" if none.
std::string renderError(const FrameParams& p)
{
    try {
        renderFrame(p, nullptr);
    } catch (const ValueError& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(NewParameters, RendererRefusesAdaptiveCapBelowSamples)
{
    // The rule: with adaptive sampling on, render.max_samples ≥ render.samples. A 2 × 2
    // frame: the cases that pass render it in direct mode.
    FrameParams p = featureScene();
    p.render.width = 2;
    p.render.height = 2;
    p.render.samples = 8;
    p.render.adaptiveThreshold = 0.01;
    p.render.maxSamples = 4;
    EXPECT_EQ(renderError(p), "render.max_samples: expected at least render.samples (8), got 4");
    p.render.maxSamples = 8; // the cap equal to the samples: allowed
    EXPECT_EQ(renderError(p), "(no error)");
    p.render.maxSamples = 4;
    p.render.adaptiveThreshold = 0; // no adaptive sampling: the cap is unused
    EXPECT_EQ(renderError(p), "(no error)");
}

TEST(NewParameters, RendererRefusesALensWithoutAFocusDistance)
{
    // The rule: a lens (aperture > 0) needs a focus distance > 0, given or the distance
    // to look_at. An orientation camera still has a look_at for the default distance;
    // here it sits at the eye.
    FrameParams p = featureScene();
    p.render.width = 2;
    p.render.height = 2;
    p.camera.aperture = 0.1;
    p.camera.hasOrientation = true;
    p.camera.lookAt = p.camera.position;
    EXPECT_EQ(renderError(p), "camera.focus_distance: a lens (aperture > 0) needs a focus distance > 0; "
                              "look_at is at the camera position");
    p.camera.focusDistance = 2.5; // given: allowed
    EXPECT_EQ(renderError(p), "(no error)");
    p.camera.focusDistance = 0;
    p.camera.aperture = 0; // a pinhole needs none
    EXPECT_EQ(renderError(p), "(no error)");
}

} // namespace
} // namespace hamilton::render
