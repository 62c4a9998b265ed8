// The thin lens (camera.aperture, camera.focus_distance): every lens ray passes through
// the pinhole ray's point on the focal plane, a point off that plane spreads over the
// analytic circle of confusion, and a render of a small sphere blurs by that much.

#include "fractal/volume.h"
#include "render/camera.h"
#include "render/renderer.h"
#include "sphere_volume.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hamilton::render {
namespace {

CameraParams lensCamera(double aperture, double focus)
{
    CameraParams c;
    c.position = {0, 0, -4};
    c.lookAt = {0, 0, 0};
    c.fov = 30;
    c.aperture = aperture;
    c.focusDistance = focus;
    return c;
}

double distanceToLine(const Ray& ray, const Vec3d& q)
{
    const Vec3d o(ray.origin), d(ray.direction);
    const Vec3d v = q - o;
    return length(v - d * dot(v, d));
}

TEST(Lens, RaysMeetOnTheFocalPlane)
{
    const Camera pinhole(lensCamera(0, 0), 64, 48);
    const Camera lens(lensCamera(0.2, 3.0), 64, 48);
    EXPECT_DOUBLE_EQ(Camera(lensCamera(0.2, 0), 64, 48).focusDistance(), 4.0); // default: |look_at − position|
    for (double x : {3.5, 32.0, 60.25})
        for (double y : {1.0, 24.0, 47.5}) {
            const Ray r0 = pinhole.ray(x, y);
            // The pinhole ray's point at depth 3 along forward (+z).
            const double t = 3.0 / double(r0.direction.z);
            const Vec3d focal = Vec3d(r0.origin) + Vec3d(r0.direction) * t;
            for (float u1 : {0.1f, 0.5f, 0.9f})
                for (float u2 : {0.2f, 0.7f}) {
                    const Ray r = lens.ray(x, y, u1, u2);
                    EXPECT_LT(distanceToLine(r, focal), 2e-6);
                    // The lens point is on the aperture's disc, in the lens plane z = −4.
                    EXPECT_NEAR(r.origin.z, -4.0f, 1e-6f);
                    EXPECT_LE(std::hypot(r.origin.x, r.origin.y), 0.2f + 1e-6f);
                }
        }
    // Aperture 0 is the pinhole ray itself.
    const Camera zero(lensCamera(0, 3.0), 64, 48);
    const Ray a = zero.ray(10.0, 20.0, 0.3f, 0.8f), b = pinhole.ray(10.0, 20.0);
    EXPECT_EQ(a.origin, b.origin);
    EXPECT_EQ(a.direction, b.direction);
}

TEST(Lens, PointOffTheFocalPlaneSpreadsOverTheCircleOfConfusion)
{
    // A point Q on the axis at depth z, seen through the lens edge A·r (sample (1⁻, ½)):
    // the ray L → Q meets the focal plane at A r (1 − F/z) from the axis, so Q appears
    // δ = A (z − F) / (z F) · H / (2 tan(fov/2)) pixels from the centre (along +r for
    // z > F): the circle of confusion's radius.
    const int W = 64, H = 48;
    const double A = 0.1, F = 3.0;
    const Camera lens(lensCamera(A, F), W, H);
    for (double z : {1.5, 2.0, 6.0, 10.0}) {
        const Vec3d q(0, 0, -4 + z);
        const double delta = A * (z - F) / (z * F) * H / (2 * std::tan(15 * M_PI / 180));
        // The sample (1⁻, ½) is the lens point o + A r; the image x grows along r.
        const float edge = 0.99999994f;
        const Ray r = lens.ray(W / 2.0 + delta, H / 2.0, edge, 0.5f);
        EXPECT_LT(distanceToLine(r, q), 1e-5 * z) << "z = " << z;
    }
}

TEST(Lens, RenderedBlurHasTheCircleOfConfusionsRadius)
{
    // A sphere of radius 0.05 at depth z = 2 (in front of the focal plane F = 4): its
    // image (radius ρ ≈ r/z · H/(2 tan 15°) pixels) spreads by the circle of confusion
    // c = A |z − F| / (z F) · H / (2 tan 15°). The covered pixels (alpha > 0) reach
    // ρ + c from the image centre, within the pixel size (1.5 pixels: a pixel's
    // centre to its far corner, and the last fraction of the disc that 64 samples miss).
    const double r = 0.05, z = 2.0, A = 0.08, F = 4.0;
    const fractal::Volume vol = testing::sphereVolume(r, {0, 0, -2}, 0.004);
    FrameParams p;
    p.camera = lensCamera(A, F);
    p.render.width = 96;
    p.render.height = 96;
    p.render.samples = 64;
    p.volume.voxelSize = 0.004;
    const double scale = p.render.height / (2 * std::tan(15 * M_PI / 180));
    const double rho = std::tan(std::asin(r / z)) * scale, coc = A * std::fabs(z - F) / (z * F) * scale;
    for (bool blurred : {false, true}) {
        if (!blurred) p.camera.aperture = 0;
        else p.camera.aperture = A;
        const Framebuffer fb = renderFrame(p, &vol);
        double reach = 0, alpha = 0;
        for (int y = 0; y < fb.height; ++y)
            for (int x = 0; x < fb.width; ++x) {
                const float a = fb.at(Channel::A, x, y);
                alpha += a;
                if (a > 0) reach = std::max(reach, std::hypot(x + 0.5 - 48, y + 0.5 - 48));
            }
        const double expected = rho + (blurred ? coc : 0);
        EXPECT_NEAR(reach, expected, 1.5) << (blurred ? "lens" : "pinhole");
        // Blur moves coverage, it does not create it: Σ alpha is the image's area π ρ².
        EXPECT_NEAR(alpha, M_PI * rho * rho, 0.1 * M_PI * rho * rho);
        std::printf("  %s: reach %.2f px, expected %.2f (ρ %.2f, c %.2f); Σα %.1f vs πρ² %.1f\n",
                    blurred ? "lens" : "pinhole", reach, expected, rho, coc, alpha, M_PI * rho * rho);
    }
}

} // namespace
} // namespace hamilton::render
