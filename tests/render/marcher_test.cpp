// The volume path against analytic answers: a level-set sphere built by OpenVDB.

#include "fractal/volume.h"
#include "render/camera.h"
#include "render/renderer.h"
#include "sphere_volume.h"
#include "../core/quat_testing.h"

#include <openvdb/tools/Composite.h>

#include <gtest/gtest.h>

#include <cmath>

namespace hamilton::render {
namespace {

using hamilton::testing::nanMax;

constexpr double kRadius = 1.0;
constexpr double kVoxel = 0.02; // 50 voxels per radius

fractal::Volume sphereVolume(double radius = kRadius, openvdb::Vec3f centre = {0, 0, 0})
{
    return testing::sphereVolume(radius, centre, kVoxel);
}

FrameParams sphereScene(int width, int height)
{
    FrameParams p;
    p.camera.position = {0.3, 0.2, -3.0};
    p.camera.lookAt = {0, 0, 0};
    p.camera.fov = 45.0;
    p.render.width = width;
    p.render.height = height;
    p.render.shadows = false;
    // The volume is a sphere, not the fractal: refining its hits on the fractal's
    // distance estimate (on by default since issue 15) would move them off it.
    p.render.refine = false;
    p.volume.voxelSize = kVoxel;
    return p;
}

/// Distance along the unit ray (o, d) to the sphere |p| = R, or −1 for a miss.
double raySphere(const Vec3d& o, const Vec3d& d, double r)
{
    const double b = dot(o, d), c = dot(o, o) - r * r, disc = b * b - c;
    return disc < 0 ? -1.0 : -b - std::sqrt(disc);
}

TEST(Marcher, SphereDepthNormalsAndSilhouette)
{
    const fractal::Volume vol = sphereVolume();
    const FrameParams p = sphereScene(96, 72);
    const Framebuffer fb = renderFrame(p, &vol);
    const Camera cam(p.camera, p.render.width, p.render.height);
    const double distance = length(p.camera.position);
    // The footprint of one pixel at the sphere (world units), plus one voxel of level-set
    // resolution: pixels farther than that from the silhouette must agree exactly.
    const double margin = cam.pixelAngle() * distance + kVoxel;
    int hits = 0, checkedSilhouette = 0;
    double worstDepth = 0, worstNormalDepth = 0, worstAngle = 0;
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x) {
            const Ray r = cam.ray(x + 0.5, y + 0.5);
            const Vec3d o(r.origin), d(r.direction);
            const double miss = length(cross(o, d)); // closest approach to the centre
            const bool hit = fb.at(Channel::A, x, y) > 0.5f;
            if (std::fabs(miss - kRadius) > margin) {
                ++checkedSilhouette;
                EXPECT_EQ(hit, miss < kRadius) << "pixel " << x << "," << y << " miss " << miss;
            }
            if (!hit) {
                EXPECT_EQ(fb.at(Channel::Z, x, y), kFarDepth);
                continue;
            }
            const double t = raySphere(o, d, kRadius);
            if (t < 0) continue; // within the silhouette margin: the level set is a voxel wider
            ++hits;
            const Vec3d n = normalize(o + d * t);
            const double cosine = -dot(n, d);
            // Depth error along the ray, and across the surface (× cos): the level
            // set's trilinear error is ~(h²/8)·∇²|p| = h²/(4R) = 0.005 voxel across the
            // surface, which a ray at incidence θ sees stretched by 1/cos θ. The depth
            // bound therefore holds across the surface on every hit pixel, and along
            // the ray where cos θ ≥ 0.2 (all but the outermost ring of pixels).
            const double err = std::fabs(fb.at(Channel::Z, x, y) - t) / kVoxel;
            worstNormalDepth = nanMax(worstNormalDepth, err * cosine);
            if (cosine >= 0.2) worstDepth = nanMax(worstDepth, err);
            const Vec3d got(fb.at(Channel::NX, x, y), fb.at(Channel::NY, x, y), fb.at(Channel::NZ, x, y));
            // Grazing pixels excepted from the normal test: where the ray meets the
            // sphere at under 15°, a 0.05-voxel depth error moves the hit along the
            // tangent by 0.2 voxel, and the analytic normal there by 0.2 voxel / R.
            if (cosine < std::sin(15.0 * M_PI / 180.0)) continue;
            const double angle = std::acos(std::clamp(dot(n, got) / length(got), -1.0, 1.0)) * 180 / M_PI;
            worstAngle = nanMax(worstAngle, angle);
            const Vec3d pos(fb.at(Channel::PX, x, y), fb.at(Channel::PY, x, y), fb.at(Channel::PZ, x, y));
            EXPECT_NEAR(length(pos), kRadius, 0.05 * kVoxel);
        }
    EXPECT_GT(hits, 1000);
    EXPECT_GT(checkedSilhouette, fb.width * fb.height * 85 / 100);
    EXPECT_LT(worstDepth, 0.05) << "voxels";
    EXPECT_LT(worstNormalDepth, 0.05) << "voxels";
    EXPECT_LT(worstAngle, 1.0) << "degrees";
}

TEST(Marcher, AxisRayHitsAtAnalyticDistance)
{
    // A 1x1 image whose single centre ray runs along +x from (−3, 0, 0).
    const fractal::Volume vol = sphereVolume();
    FrameParams p = sphereScene(1, 1);
    p.camera.position = {-3, 0, 0};
    const Framebuffer fb = renderFrame(p, &vol);
    EXPECT_NEAR(fb.at(Channel::Z, 0, 0), 3.0 - kRadius, 0.05 * kVoxel);
    EXPECT_NEAR(fb.at(Channel::NX, 0, 0), -1.0, 1e-4);
}

TEST(Marcher, CameraLookingAwaySeesBackground)
{
    const fractal::Volume vol = sphereVolume();
    FrameParams p = sphereScene(32, 24);
    p.camera.lookAt = {0.3, 0.2, -6.0};
    p.render.background = {0.25, 0.5, 0.75};
    const Framebuffer fb = renderFrame(p, &vol);
    // A coloured background is opaque: A = 1 and its colour where it shows (issue 27:
    // colour under A = 0 is a veil in a compositor's "over").
    for (std::size_t i = 0; i < fb.pixelCount(); ++i) {
        ASSERT_EQ(fb.plane(Channel::A)[i], 1.0f);
        ASSERT_EQ(fb.plane(Channel::Z)[i], kFarDepth);
        ASSERT_FLOAT_EQ(fb.plane(Channel::G)[i], 0.5f);
    }
}

TEST(Marcher, CameraInsideTheVolumeBoundsSeesTheFarSide)
{
    // Two spheres of radius ½ at x = ±1; the camera sits between them, inside the
    // volume's bounding box but outside the solid, and sees each at distance ½.
    fractal::Volume vol = sphereVolume(0.5, {-1, 0, 0});
    openvdb::tools::csgUnion(*vol.surface, *sphereVolume(0.5, {1, 0, 0}).surface);
    FrameParams p = sphereScene(1, 1);
    p.camera.position = {0, 0, 0};
    p.camera.lookAt = {1, 0, 0};
    Framebuffer fb = renderFrame(p, &vol);
    EXPECT_NEAR(fb.at(Channel::Z, 0, 0), 0.5, 0.05 * kVoxel);
    p.camera.lookAt = {-1, 0, 0};
    fb = renderFrame(p, &vol);
    EXPECT_NEAR(fb.at(Channel::Z, 0, 0), 0.5, 0.05 * kVoxel);
}

TEST(Marcher, CameraInsideTheSolidIsEmbedded)
{
    const fractal::Volume vol = sphereVolume();
    FrameParams p = sphereScene(8, 6);
    p.camera.position = {0.1, 0, 0};
    const Framebuffer fb = renderFrame(p, &vol);
    for (std::size_t i = 0; i < fb.pixelCount(); ++i) {
        ASSERT_EQ(fb.plane(Channel::A)[i], 1.0f);
        ASSERT_EQ(fb.plane(Channel::Z)[i], 0.0f);
    }
}

TEST(Marcher, AnEmptyVolumeShowsABlackBackgroundTransparentAndAColoredOneOpaque)
{
    openvdb::initialize();
    fractal::Volume vol;
    vol.surface = openvdb::createLevelSet<openvdb::FloatGrid>(kVoxel, 3.0);
    vol.voxelSize = kVoxel;
    FrameParams p = sphereScene(16, 12);
    // Over black (the default) the background is transparent and clean: A = 0 and
    // R = G = B = 0, premultiplied; a coloured one is opaque.
    const Framebuffer clear = renderFrame(p, &vol);
    for (std::size_t i = 0; i < clear.pixelCount(); ++i) {
        ASSERT_EQ(clear.plane(Channel::A)[i], 0.0f);
        for (Channel c : {Channel::R, Channel::G, Channel::B}) ASSERT_EQ(clear.plane(c)[i], 0.0f);
    }
    p.render.background = {0.1, 0.2, 0.3};
    const Framebuffer fb = renderFrame(p, &vol);
    for (std::size_t i = 0; i < fb.pixelCount(); ++i) {
        ASSERT_EQ(fb.plane(Channel::A)[i], 1.0f);
        ASSERT_FLOAT_EQ(fb.plane(Channel::B)[i], 0.3f);
    }
}

} // namespace
} // namespace hamilton::render
