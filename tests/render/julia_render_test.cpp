// The volume path on real fractal volumes: the c = 0 unit ball and the classic set
// against the direct mode (the analytic distance estimate, no volume).

#include "fractal/volume.h"
#include "render/camera.h"
#include "render/direct.h"
#include "render/renderer.h"
#include "../core/quat_testing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>

namespace hamilton::render {
namespace {

using hamilton::testing::nanMax;

/// The radius of the c = 0 surface: ½ r ln r = ε (Newton from r = 1 + 2ε).
double ballRadius(double eps)
{
    double r = 1.0 + 2.0 * eps;
    for (int i = 0; i < 50; ++i) r -= (0.5 * r * std::log(r) - eps) / (0.5 * (std::log(r) + 1.0));
    return r;
}

TEST(JuliaRender, ZeroConstantHitsTheBallAtTheAnalyticDistance)
{
    openvdb::initialize();
    FrameParams p;
    p.fractal.c = Quatd(0, 0, 0, 0);
    p.volume.voxelSize = 3.0 / 128.0;
    p.render.width = 1;
    p.render.height = 1;
    p.camera.position = {-3, 0, 0};
    p.camera.lookAt = {0, 0, 0};
    const fractal::Volume vol = fractal::buildVolume(p.fractal, p.volume);
    const double h = vol.voxelSize;
    const double expected = 3.0 - ballRadius(p.fractal.epsilonFor(h)); // ≈ 2 − 2ε
    const Framebuffer fb = renderFrame(p, &vol);
    ASSERT_EQ(fb.at(Channel::A, 0, 0), 1.0f);
    // The level set holds s = ½ r ln r − ε at voxel centres; trilinear along the axis
    // is linear in x, so the error is the curvature of s over one voxel: s'' h²/8 with
    // s'' = 1/(2r), i.e. h/16 voxel-relative ≈ 0.0015 world units at h = 3/128.
    EXPECT_NEAR(fb.at(Channel::Z, 0, 0), expected, 0.1 * h);
    EXPECT_NEAR(fb.at(Channel::NX, 0, 0), -1.0, 1e-3);
    // The direct mode finds the same root of the analytic s to 1/100 voxel.
    const Framebuffer direct = renderFrame(p, nullptr);
    EXPECT_NEAR(direct.at(Channel::Z, 0, 0), expected, 0.01 * h);
}

TEST(JuliaRender, RefinementRecoversTheAnalyticRootFromACoarseVolume)
{
    // At 64 voxels across, the volume's trilinear s is off the analytic root by its
    // curvature over a cell; the refinement bisects the analytic s itself, stopping
    // at |s| < 1/200 voxel or a 1/100-voxel bracket. |∇s| = ½(1 + ln r) ≈ ½ here, so
    // the refined root lies within 0.01 voxel of the surface across it (the error
    // along the ray, times cos θ). Compared on a grid of off-axis rays.
    openvdb::initialize();
    FrameParams p;
    p.fractal.c = Quatd(0, 0, 0, 0);
    p.volume.voxelSize = 3.0 / 64.0;
    p.render.width = 16;
    p.render.height = 12;
    p.render.shadows = false;
    p.camera.position = {-3, 0.4, 0.3};
    p.camera.lookAt = {0, 0, 0};
    const fractal::Volume vol = fractal::buildVolume(p.fractal, p.volume);
    const double h = vol.voxelSize;
    const double r = ballRadius(p.fractal.epsilonFor(h));
    p.render.refine = false; // the volume's own hits (refine is on by default since issue 15)
    const Framebuffer coarse = renderFrame(p, &vol);
    p.render.refine = true;
    const Framebuffer refined = renderFrame(p, &vol);
    const Camera cam(p.camera, p.render.width, p.render.height);
    double worstCoarse = 0, worstRefined = 0;
    int hits = 0;
    for (int y = 0; y < p.render.height; ++y)
        for (int x = 0; x < p.render.width; ++x) {
            const Ray ray = cam.ray(x + 0.5, y + 0.5);
            const Vec3d o(ray.origin), d(ray.direction);
            const double b = dot(o, d), disc = b * b - (dot(o, o) - r * r);
            if (disc < 0.05 || refined.at(Channel::A, x, y) == 0.0f) continue; // grazing rays
            const double t = -b - std::sqrt(disc), cosine = std::sqrt(disc) / r;
            ++hits;
            worstCoarse = nanMax(worstCoarse, std::fabs(coarse.at(Channel::Z, x, y) - t) * cosine / h);
            worstRefined = nanMax(worstRefined, std::fabs(refined.at(Channel::Z, x, y) - t) * cosine / h);
        }
    EXPECT_GT(hits, 20);
    EXPECT_LT(worstRefined, 0.0105) << "voxels across the surface";
    EXPECT_LT(worstRefined, worstCoarse) << worstCoarse;
}

/// Renders the classic set from a volume (resolution voxels across [-1.5, 1.5]³,
/// dense or culled build) and in direct mode, and checks that they agree.
void expectVolumeMatchesDirectMode(int resolution, bool dense)
{
    openvdb::initialize();
    FrameParams p; // the classic scene's defaults: c, camera, light
    p.volume.voxelSize = 3.0 / resolution;
    p.render.width = 160;
    p.render.height = 120;
    p.render.shadows = false;
    fractal::BuildOptions options;
    options.dense = dense;
    const fractal::Volume vol = fractal::buildVolume(p.fractal, p.volume, options);
    const Framebuffer volumeFb = renderFrame(p, &vol);
    const Framebuffer directFb = renderFrame(p, nullptr);
    const double h = vol.voxelSize;
    // A pixel on a depth edge of the direct image (a 4-neighbour that misses, or whose
    // depth differs by more than 4 voxels) sees a silhouette or a crevice: there a
    // sub-voxel shift of the surface moves its ray onto another surface.
    const int w = directFb.width, ht = directFb.height;
    auto isEdge = [&](int x, int y) {
        const float z = directFb.at(Channel::Z, x, y);
        const int nb[4][2] = {{x - 1, y}, {x + 1, y}, {x, y - 1}, {x, y + 1}};
        for (const auto& q : nb) {
            if (q[0] < 0 || q[1] < 0 || q[0] >= w || q[1] >= ht) continue;
            if (directFb.at(Channel::A, q[0], q[1]) < 0.5f) return true;
            if (std::fabs(directFb.at(Channel::Z, q[0], q[1]) - z) > 4 * h) return true;
        }
        return false;
    };
    std::size_t agree = 0, both = 0, depthOk = 0, hits = 0;
    for (int y = 0; y < ht; ++y)
        for (int x = 0; x < w; ++x) {
            const bool a = volumeFb.at(Channel::A, x, y) > 0.5f, b = directFb.at(Channel::A, x, y) > 0.5f;
            agree += a == b;
            hits += a;
            if (a && b && !isEdge(x, y)) {
                ++both;
                const double dz = std::fabs(volumeFb.at(Channel::Z, x, y) - directFb.at(Channel::Z, x, y));
                depthOk += dz <= h;
            }
        }
    const double n = double(volumeFb.pixelCount());
    EXPECT_GT(hits, volumeFb.pixelCount() / 10); // the set fills a good part of the frame
    EXPECT_GE(agree / n, 0.99) << agree << " of " << n << " at " << resolution << "³, dense " << dense;
    EXPECT_GT(both, std::size_t(hits * 3 / 4)) << resolution << "³, dense " << dense;
    EXPECT_GE(double(depthOk) / double(both), 0.99) << depthOk << " of " << both;
}

TEST(JuliaRender, VolumeMatchesDirectModeOnTheClassicSet)
{
    // A dense build (every voxel evaluated) tests the renderer alone...
    expectVolumeMatchesDirectMode(256, /*dense=*/true);
}

TEST(JuliaRender, CulledVolumeMatchesDirectModeOnTheClassicSet)
{
    // ...and the default, culled build is what users render: the builder's culling
    // must not open holes that the renderer would show.
    expectVolumeMatchesDirectMode(256, /*dense=*/false);
}

/// Hit pixels whose normal AOV has a component exactly 0, or three components of equal
/// size to 1e-3: the normals that central differences give on ∂K_N, where s is the
/// constant −ε inside (render/direct.h, refine).
int snappedNormals(const Framebuffer& fb)
{
    int count = 0;
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x) {
            if (fb.at(Channel::A, x, y) != 1.0f) continue;
            const float a = std::fabs(fb.at(Channel::NX, x, y)), b = std::fabs(fb.at(Channel::NY, x, y)),
                        c = std::fabs(fb.at(Channel::NZ, x, y));
            const bool diagonal = std::fabs(a - b) < 1e-3f && std::fabs(b - c) < 1e-3f;
            if (a == 0.0f || b == 0.0f || c == 0.0f || diagonal) ++count;
        }
    return count;
}

TEST(JuliaRender, BatchedOrbitValuesAreTheScalarKernelsBitwise)
{
    // refine() runs on signedValues and escapeValues (batches of 4 or 8 orbits);
    // each value must be the scalar kernel's to the bit (same operations, same order,
    // no FMA), or refined pictures would depend on how points are grouped. Random
    // points about the classic set (orbits escape at every step count, or never) on
    // a slice off the default; and about a z³ set (the cube's batched orbits run the
    // same formula text, fractal/formula.h, on SIMD lanes).
    // The hypercomplex sqr and cube (fractal/hypercomplex.h) too: SIMD steps as well.
    const std::pair<Algebra, Formula> cases[] = {{Algebra::Quaternion, Formula::Z2},
                                                 {Algebra::Quaternion, Formula::Z3},
                                                 {Algebra::Hypercomplex, Formula::Z2},
                                                 {Algebra::Hypercomplex, Formula::Z3}};
    for (const auto& [algebra, formula] : cases) {
        FractalParams f;
        f.slice = 0.13;
        f.formula = formula;
        f.algebra = algebra;
        if (formula == Formula::Z3) f.c = Quatd(-0.45, 0.3, 0.2, 0.1);
        if (algebra == Algebra::Hypercomplex) f.c = formula == Formula::Z3 ? Quatd(-0.2, 0.55, 0.1, -0.1)
                                                                           : Quatd(-0.5, 0.4, 0.1, 0.05);
        VolumeParams v;
        v.voxelSize = 3.0 / 256.0;
        const DirectTracer tracer(f, v);
        std::mt19937 rng(17);
        std::uniform_real_distribution<double> u(-1.3, 1.3);
        const auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
        int kinds[2] = {0, 0};
        for (int trial = 0; trial < 4000; ++trial) {
            Vec3d p[8];
            for (Vec3d& q : p) q = Vec3d(u(rng), u(rng), u(rng));
            const int count = 1 + trial % 8;
            double s[8], smooth[8], e[8];
            tracer.signedValues(p, count, s, smooth);
            tracer.escapeValues(p, count, e);
            for (int i = 0; i < count; ++i) {
                const fractal::JuliaSample js = fractal::sample(f, p[i]);
                ASSERT_TRUE(same(s[i], std::max(js.distance, 0.0) - f.epsilonFor(v.voxelSize))) << trial;
                ASSERT_TRUE(same(smooth[i], js.smoothIterations)) << trial;
                ASSERT_TRUE(same(e[i], fractal::escapeDistance(f, p[i]))) << trial;
                ++kinds[js.escaped ? 1 : 0];
            }
        }
        // Both kinds of point were tried (the test cannot pass on one branch only).
        EXPECT_GT(kinds[0], 100) << int(algebra) << " " << int(formula);
        EXPECT_GT(kinds[1], 100) << int(algebra) << " " << int(formula);
    }
}

/// The refinement tests' setting: the classic set at 256³, the direct tracer at each
/// batch width (1: the scalar kernel, 4, 8) and the classic still's camera over a
/// 128 × 72 grid.
struct RefineSetting {
    FractalParams f;
    VolumeParams v = [] {
        VolumeParams p;
        p.voxelSize = 3.0 / 256.0;
        return p;
    }();
    DirectTracer scalar{f, v, 1}, four{f, v, 4}, eight{f, v, 8};
    Camera camera{[] {
                      CameraParams c;
                      c.position = Vec3d(0, 0, -3.2);
                      return c;
                  }(),
                  128, 72};
    std::unique_ptr<Tracer::Context> ctx{scalar.newContext()};
};

/// Hits equal to the bit: distance, position, normal and count.
bool sameHit(const Hit& a, const Hit& b)
{
    const auto same = [](float x, float y) { return std::memcmp(&x, &y, sizeof x) == 0; };
    return same(a.t, b.t) && same(a.position.x, b.position.x) && same(a.position.y, b.position.y) &&
           same(a.position.z, b.position.z) && same(a.normal.x, b.normal.x) && same(a.normal.y, b.normal.y) &&
           same(a.normal.z, b.normal.z) && same(a.iterations, b.iterations);
}

TEST(JuliaRender, RefinementIsTheSameForEveryBatchWidth)
{
    // refine() walks bisect's steps through batches of 8 or 4 orbits (a binary tree
    // of midpoints per batch); it must end on the scalar bisection's very hit: t,
    // position, normal (the escape-mode one on the boundary of K_N included) and count.
    // Rays from the classic still's camera through a 128 × 72 grid, each refined from
    // a start off the analytic hit by up to ±1.5 voxels (as a volume's hit may be).
    const RefineSetting setting;
    const FractalParams& f = setting.f;
    const VolumeParams& v = setting.v;
    const DirectTracer &scalar = setting.scalar, &four = setting.four, &eight = setting.eight;
    const Camera& camera = setting.camera;
    Tracer::Context* ctx = setting.ctx.get();
    const auto same = sameHit;
    int refined = 0, nearBoundary = 0;
    for (int y = 0; y < 72; ++y)
        for (int x = 0; x < 128; ++x) {
            const Ray ray = camera.ray(x + 0.5, y + 0.5);
            Hit start;
            if (!scalar.intersect(*ctx, ray, 0.0f, 1e30f, &start)) continue;
            start.t += float(v.voxelSize * (double((x * 7 + y * 13) % 31) / 10.0 - 1.5));
            Hit a = start, b = start, c = start;
            const bool ra = scalar.refine(ray, 2.0 * v.voxelSize, &a);
            ASSERT_EQ(four.refine(ray, 2.0 * v.voxelSize, &b), ra) << x << "," << y;
            ASSERT_EQ(eight.refine(ray, 2.0 * v.voxelSize, &c), ra) << x << "," << y;
            if (!ra) continue;
            ++refined;
            EXPECT_TRUE(same(a, b)) << "4 lanes, pixel " << x << "," << y;
            EXPECT_TRUE(same(a, c)) << "8 lanes, pixel " << x << "," << y;
            // Hits on ∂K_N, where the escape-mode normal is taken, have counts near N + 1.
            nearBoundary += a.iterations > float(f.maxIterations) + 0.9f;
        }
    EXPECT_GT(refined, 2000); // the set fills much of the frame
    EXPECT_GT(nearBoundary, 50); // ∂K_N hits were among them
    std::printf("refined %d hits, %d near the boundary of K_N\n", refined, nearBoundary);
}

TEST(JuliaRender, RefiningAPacketIsRefiningEachHit)
{
    // The renderer refines a packet's hits together (refineMany: the rays bisected
    // in lockstep, one point of each per batch). Each must be refine()'s own hit to
    // the bit, and the same for any mix of lanes: runs of 1 to 8 rays of a row, some
    // missing the set, some with no sign change in the window, starts off the
    // analytic hit by up to ±2.5 voxels.
    const RefineSetting setting;
    const VolumeParams& v = setting.v;
    const DirectTracer &scalar = setting.scalar, &four = setting.four, &eight = setting.eight;
    const Camera& camera = setting.camera;
    Tracer::Context* ctx = setting.ctx.get();
    const auto same = sameHit;
    const double window = 2.0 * v.voxelSize;
    int lockstep = 0, refused = 0, packets = 0;
    for (int y = 0; y < 72; ++y)
        for (int x0 = 0, count = 1 + y % 8; x0 < 128; x0 += count, count = 1 + (count + 3) % 8) {
            const int n = std::min(count, 128 - x0);
            Ray rays[8];
            Hit start[8];
            bool found[8];
            int hits = 0;
            for (int i = 0; i < n; ++i) {
                rays[i] = camera.ray(x0 + i + 0.5, y + 0.5);
                found[i] = scalar.intersect(*ctx, rays[i], 0.0f, 1e30f, &start[i]);
                if (!found[i]) continue;
                ++hits;
                start[i].t += float(v.voxelSize * (double((x0 * 7 + i * 5 + y * 13) % 51) / 10.0 - 2.5));
                start[i].normal = Vec3f(0.0f, 0.0f, -1.0f); // the "volume's" normal, kept where no better
            }
            Hit expected[8];
            bool expectedRefined[8];
            for (int i = 0; i < n; ++i) {
                expected[i] = start[i];
                expectedRefined[i] = found[i] && scalar.refine(rays[i], window, &expected[i]);
                refused += found[i] && !expectedRefined[i];
            }
            for (const DirectTracer* tracer : {&scalar, &four, &eight}) {
                Hit got[8];
                bool refined[8];
                std::copy(start, start + n, got);
                tracer->refineMany(rays, found, n, window, got, refined);
                for (int i = 0; i < n; ++i) {
                    ASSERT_EQ(refined[i], expectedRefined[i]) << "pixel " << x0 + i << "," << y;
                    if (found[i]) {
                        EXPECT_TRUE(same(got[i], expected[i])) << "pixel " << x0 + i << "," << y;
                    }
                }
            }
            ++packets;
            lockstep += hits >= 4; // refineMany's lockstep (fewer hits go one by one)
        }
    EXPECT_GT(lockstep, 300); // packets of four hits or more were refined together...
    EXPECT_GT(refused, 50);   // ...and windows with no sign change were among the lanes
    std::printf("%d packets, %d in lockstep; %d hits not refined\n", packets, lockstep, refused);
}

TEST(JuliaRender, RefinedNormalsDoNotSnapOnTheBoundaryOfKN)
{
    // The classic set at 256³, one sample per pixel. Over much of it the surface is
    // ∂K_N, where the analytic s jumps from −ε to d − ε > 0; the refined normal's
    // central differences there only told which samples escaped and snapped to
    // (±1, ±1, ±1)/√3 or to diagonals with a component exactly 0, up to a quarter turn
    // off the neighbours': dotted lines and speckled shadow edges under a hard light
    // (issue 15; 494 of 34317 hit pixels of the classic still at 480×270 before the
    // fix). The refined normal there is the escape-mode value's gradient (direct.h):
    // no normal of that shape may remain, as on the volume's own (unrefined) normals.
    openvdb::initialize();
    FrameParams p;
    p.volume.voxelSize = 3.0 / 256.0;
    p.render.width = 480;
    p.render.height = 270;
    const fractal::Volume vol = fractal::buildVolume(p.fractal, p.volume);
    p.render.refine = false;
    const Framebuffer plain = renderFrame(p, &vol);
    p.render.refine = true;
    const Framebuffer refined = renderFrame(p, &vol);
    int hits = 0;
    for (int y = 0; y < refined.height; ++y)
        for (int x = 0; x < refined.width; ++x) hits += refined.at(Channel::A, x, y) == 1.0f;
    EXPECT_GT(hits, 20000); // the set fills much of the frame
    EXPECT_EQ(snappedNormals(plain), 0);
    EXPECT_EQ(snappedNormals(refined), 0);
}

TEST(JuliaRender, CulledAndDenseVolumesRenderTheSameImageAt512)
{
    // At the default 512³ the culled build must give the very picture of the
    // dense one (the builder promises equal values on every active voxel).
    openvdb::initialize();
    FrameParams p;
    p.render.width = 160;
    p.render.height = 120;
    fractal::BuildOptions dense;
    dense.dense = true;
    const fractal::Volume culledVol = fractal::buildVolume(p.fractal, p.volume);
    const fractal::Volume denseVol = fractal::buildVolume(p.fractal, p.volume, dense);
    EXPECT_TRUE(renderFrame(p, &culledVol).isIdentical(renderFrame(p, &denseVol)));
}

} // namespace
} // namespace hamilton::render
