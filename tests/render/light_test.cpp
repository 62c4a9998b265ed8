// Soft lights (light[N].radius, light[N].angle, render.shadow_samples) against their
// analytic answers: an open surface receives what the hard light gives; a sphere
// between a floor point and the light hides the overlap of two spherical caps.

#include "analytic_tracer.h"
#include "render/shading.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

namespace hamilton::render {
namespace {

using testing::Sphere;
using testing::SphereTracer;

/// Solid angle of the intersection of two spherical caps of angular radii a1, a2 whose
/// centres are γ apart (Tovchigrechko & Vakser 2001, eq. 4; the closed form of the
/// overlap of two cones).
double capOverlap(double a1, double a2, double g)
{
    if (g >= a1 + a2) return 0.0;
    if (g <= std::fabs(a1 - a2)) return 2 * M_PI * (1 - std::cos(std::min(a1, a2)));
    const double c1 = std::cos(a1), c2 = std::cos(a2), cg = std::cos(g);
    const double s1 = std::sin(a1), s2 = std::sin(a2), sg = std::sin(g);
    return 2 * (M_PI - std::acos((cg - c1 * c2) / (s1 * s2)) - c1 * std::acos((c2 - cg * c1) / (sg * s1)) -
                c2 * std::acos((c1 - cg * c2) / (sg * s2)));
}

/// The cone of sphere s seen from p: axis and half-angle.
void coneOf(const Sphere& s, const Vec3d& p, Vec3d* axis, double* half)
{
    const Vec3d d = s.centre - p;
    *axis = normalize(d);
    *half = std::asin(s.radius / length(d));
}

/// (1/(π sin²θ)) ∫_cone V(ω) (n·ω)⁺ dω by the midpoint rule over (cos θ, φ) in the
/// light's cone (uniform in solid angle), V by exact ray–sphere tests against the
/// occluder: an implementation independent of the shader's sampling.
double coneIntegral(const Vec3d& p, const Vec3d& n, const Vec3d& axis, double half, const Sphere* occluder)
{
    const int nt = 400, np = 800;
    Vec3d t = std::fabs(axis.x) < 0.9 ? normalize(cross(axis, Vec3d(1, 0, 0))) : normalize(cross(axis, Vec3d(0, 1, 0)));
    const Vec3d b = cross(axis, t);
    const double cosMax = std::cos(half);
    const double cell = (1 - cosMax) / nt * (2 * M_PI / np);
    double sum = 0;
    for (int i = 0; i < nt; ++i) {
        const double c = 1 - (i + 0.5) * (1 - cosMax) / nt, s = std::sqrt(1 - c * c);
        for (int j = 0; j < np; ++j) {
            const double phi = (j + 0.5) * 2 * M_PI / np;
            const Vec3d w = t * (s * std::cos(phi)) + b * (s * std::sin(phi)) + axis * c;
            const double nw = dot(n, w);
            if (nw <= 0) continue;
            if (occluder) {
                const Vec3d o = p - occluder->centre;
                const double bb = dot(o, w), cc = dot(o, o) - occluder->radius * occluder->radius;
                if (bb * bb - cc >= 0 && -bb - std::sqrt(bb * bb - cc) > 0) continue;
            }
            sum += nw * cell;
        }
    }
    return sum / (M_PI * std::sin(half) * std::sin(half));
}

FrameParams lightScene(const LightParams& light, int shadowSamples)
{
    FrameParams p;
    p.lights = {light};
    p.material.albedo = {1, 1, 1};
    p.material.diffuse = 1.0;
    p.material.specular = 0.0;
    p.material.ambient = 0.0;
    p.render.shadowSamples = shadowSamples;
    return p;
}

/// The mean of shade() (red channel) over `pixels` pixels × `samples` camera samples.
double meanShade(const Shader& shader, const Tracer& tracer, const Hit& hit, int pixels, int samples)
{
    std::unique_ptr<Tracer::Context> ctx(tracer.newContext());
    const Ray view{hit.position + hit.normal, -hit.normal};
    double sum = 0;
    for (int i = 0; i < pixels; ++i)
        for (int k = 0; k < samples; ++k)
            sum += shader.shade(hit, view, tracer, *ctx, std::uint64_t(i), k, nullptr).color.x;
    return sum / (double(pixels) * samples);
}

TEST(SoftLight, OpenSurfaceReceivesTheHardLightsIrradiance)
{
    // A surface tilted by β from the light's axis, the cone wholly above its horizon:
    // ∫_cone (n·ω) dω = n · ∫_cone ω dω = cos β · π sin²θ, so S = cos β exactly: the
    // hard light's n·l. Each sample lies in [cos(β+θ), cos(β−θ)] · 2/(1 + cos θ): its
    // standard deviation is at most half that range; allow 4σ over all samples.
    const double D = 4.0, R = 1.0, beta = 30 * M_PI / 180;
    LightParams light;
    light.position = {0, D, 0};
    light.radius = R;
    const Shader shader(lightScene(light, 4));
    const SphereTracer tracer({});
    Hit hit;
    hit.position = {0, 0, 0};
    hit.normal = Vec3f(float(std::sin(beta)), float(std::cos(beta)), 0);
    const int pixels = 512, samples = 4;
    const double mean = meanShade(shader, tracer, hit, pixels, samples);
    const double theta = std::asin(R / D);
    const double sigma = (std::cos(beta - theta) - std::cos(beta + theta)) / (1 + std::cos(theta)) /
                         std::sqrt(double(pixels) * samples * 4);
    EXPECT_NEAR(mean, std::cos(beta), 4 * sigma);
    std::printf("  open: %.6f, expected cos β = %.6f (σ %.2g)\n", mean, std::cos(beta), sigma);
}

TEST(SoftLight, ShadowRaysCoverTheSphereLightUniformlyInSolidAngle)
{
    // A floor point under a sphere light of radius R at height H and an occluding sphere
    // beside the axis: the fraction of the light's shadow directions that the occluder
    // stops is Ω(light ∩ occluder) / Ω(light), the overlap of two caps. Umbra, penumbra
    // and full light at three offsets of the occluder; binomial error 4σ.
    const double H = 5.0, R = 1.0, r = 0.5, h = 2.0;
    LightParams light;
    light.position = {0, H, 0};
    light.radius = R;
    const int shadowSamples = 8;
    const Shader shader(lightScene(light, shadowSamples));
    const Vec3d p(0, 0, 0);
    Vec3d axisL;
    double halfL;
    coneOf(Sphere{light.position, R}, p, &axisL, &halfL);
    for (const double offset : {0.0, 0.45, 0.7, 1.5}) {
        const Sphere occluder{Vec3d(offset, h, 0), r};
        const SphereTracer tracer({occluder});
        std::unique_ptr<Tracer::Context> ctx(tracer.newContext());
        Vec3d axisO;
        double halfO;
        coneOf(occluder, p, &axisO, &halfO);
        const double gamma = std::acos(std::clamp(dot(axisL, axisO), -1.0, 1.0));
        const double expected = 1 - capOverlap(halfL, halfO, gamma) / (2 * M_PI * (1 - std::cos(halfL)));
        Hit hit;
        hit.position = Vec3f(p);
        hit.normal = {0, 1, 0};
        int rays = 0, visible = 0;
        for (int i = 0; i < 2048; ++i)
            for (int j = 0; j < shadowSamples; ++j) {
                Ray ray;
                float tMax;
                ASSERT_TRUE(shader.shadowRay(hit, 0, tracer.voxelSize(), std::uint64_t(i), 0, j, &ray, &tMax));
                // Every direction lies in the light's cone and ends on its sphere.
                ASSERT_GE(dot(Vec3d(ray.direction), axisL), std::cos(halfL) - 1e-6);
                const Vec3d end = Vec3d(ray.at(tMax));
                ASSERT_NEAR(length(end - light.position), R, 1e-3);
                ++rays;
                if (!tracer.isOccluded(*ctx, ray, 0.0f, tMax)) ++visible;
            }
        const double fraction = double(visible) / rays;
        const double sigma = std::sqrt(std::max(expected * (1 - expected), 1e-4) / rays);
        EXPECT_NEAR(fraction, expected, 4 * sigma) << "occluder at x = " << offset;
        std::printf("  occluder at x = %.2f: visible %.5f, analytic %.5f (σ %.2g)\n", offset, fraction, expected,
                    sigma);
    }
}

TEST(SoftLight, PenumbraShadingMatchesTheConeIntegral)
{
    // shade() in a penumbra against the midpoint-rule integral of V (n·ω) over the cone.
    // The estimate per sample is bounded by 2/(1 + cos θ); 4σ of that bound over all.
    const double H = 5.0, R = 1.0;
    LightParams light;
    light.position = {0.5, H, 0.2};
    light.radius = R;
    const Shader shader(lightScene(light, 8));
    const Sphere occluder{Vec3d(0.5, 2.0, 0), 0.5};
    const SphereTracer tracer({occluder});
    Hit hit;
    hit.position = {0, 0, 0};
    hit.normal = Vec3f(normalize(Vec3d(0.2, 1, 0)));
    Vec3d axis;
    double half;
    coneOf(Sphere{light.position, R}, Vec3d(0, 0, 0), &axis, &half);
    const double expected = coneIntegral(Vec3d(0, 0, 0), Vec3d(hit.normal), axis, half, &occluder);
    const int pixels = 1024, samples = 2;
    const double mean = meanShade(shader, tracer, hit, pixels, samples);
    const double sigma = 2 / (1 + std::cos(half)) * 0.5 / std::sqrt(double(pixels) * samples * 8);
    EXPECT_GT(expected, 0.1); // a penumbra: neither dark
    EXPECT_LT(expected, 0.9 * dot(Vec3d(hit.normal), axis)); // nor fully lit
    EXPECT_NEAR(mean, expected, 4 * sigma);
    std::printf("  penumbra: %.5f, integral %.5f (σ %.2g)\n", mean, expected, sigma);
}

TEST(SoftLight, SunDiscOfAngleGivesTheCapOverlap)
{
    // A directional light of apparent diameter 10° straight down onto a floor point and
    // a sphere whose cone overlaps the disc's.
    LightParams sun;
    sun.type = LightType::Directional;
    sun.direction = {0, -1, 0};
    sun.angle = 10.0;
    const Shader shader(lightScene(sun, 8));
    const Sphere occluder{Vec3d(0.5, 6.0, 0), 0.3};
    const SphereTracer tracer({occluder});
    std::unique_ptr<Tracer::Context> ctx(tracer.newContext());
    Vec3d axisO;
    double halfO;
    coneOf(occluder, Vec3d(0, 0, 0), &axisO, &halfO);
    const double halfL = 5 * M_PI / 180;
    const double gamma = std::acos(axisO.y);
    const double expected = 1 - capOverlap(halfL, halfO, gamma) / (2 * M_PI * (1 - std::cos(halfL)));
    ASSERT_GT(expected, 0.05);
    ASSERT_LT(expected, 0.95);
    Hit hit;
    hit.normal = {0, 1, 0};
    int rays = 0, visible = 0;
    for (int i = 0; i < 2048; ++i)
        for (int j = 0; j < 8; ++j) {
            Ray ray;
            float tMax;
            ASSERT_TRUE(shader.shadowRay(hit, 0, tracer.voxelSize(), std::uint64_t(i), 1, j, &ray, &tMax));
            EXPECT_TRUE(std::isinf(tMax));
            ++rays;
            if (!tracer.isOccluded(*ctx, ray, 0.0f, tMax)) ++visible;
        }
    const double fraction = double(visible) / rays;
    EXPECT_NEAR(fraction, expected, 4 * std::sqrt(expected * (1 - expected) / rays));
    std::printf("  sun: visible %.5f, analytic %.5f\n", fraction, expected);
}

TEST(SoftLight, CapOverlapFormulaMatchesQuadrature)
{
    // The closed form used above against the midpoint rule over the first cap (counting
    // directions inside the second).
    const double a1 = 0.3, a2 = 0.2, g = 0.35;
    const int nt = 2000, np = 2000;
    double sum = 0;
    const Vec3d c2(std::sin(g), 0, std::cos(g));
    for (int i = 0; i < nt; ++i) {
        const double c = 1 - (i + 0.5) * (1 - std::cos(a1)) / nt, s = std::sqrt(1 - c * c);
        for (int j = 0; j < np; ++j) {
            const double phi = (j + 0.5) * 2 * M_PI / np;
            if (dot(Vec3d(s * std::cos(phi), s * std::sin(phi), c), c2) >= std::cos(a2)) sum += 1;
        }
    }
    const double quadrature = sum * (1 - std::cos(a1)) / nt * 2 * M_PI / np;
    // The indicator's quadrature errs by its boundary cells: ~2·10⁻⁴ relative here (the
    // 2000 × 2000 cells cut by the second cap's edge); 10⁻³ still tells a wrong formula.
    EXPECT_NEAR(capOverlap(a1, a2, g), quadrature, 1e-3 * quadrature);
}

TEST(SoftLight, RadiusZeroIsTheHardLight)
{
    // radius 0: one ray along l whatever shadow_samples is, the hard light's shading.
    LightParams light;
    light.position = {1, 4, -2};
    const Shader soft(lightScene(light, 16));
    const Shader hard(lightScene(light, 1));
    const SphereTracer tracer({Sphere{Vec3d(0.3, 2, -1), 0.2}});
    std::unique_ptr<Tracer::Context> ctx(tracer.newContext());
    Hit hit;
    hit.normal = Vec3f(normalize(Vec3d(0.1, 1, -0.3)));
    const Ray view{{0, 1, -1}, Vec3f(normalize(Vec3d(0, -1, 1)))};
    ShadeCounters counters;
    const Vec3f a = soft.shade(hit, view, tracer, *ctx, 3, 0, &counters).color;
    const Vec3f b = hard.shade(hit, view, tracer, *ctx, 3, 0, nullptr).color;
    EXPECT_EQ(a, b);
    EXPECT_EQ(counters.shadowRays, 1u);
}

} // namespace
} // namespace hamilton::render
