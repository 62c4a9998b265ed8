// The escape-mode surface (fractal.surface = "escape", issue 8) in the renderer: the
// direct mode's root on the c = 0 ball, the volume path against the direct mode on
// three sets, and our silhouettes against POV-Ray 3.7's julia_fractal (an independent
// renderer of the same set; skipped when /usr/bin/povray is absent).

#include "core/convention.h"
#include "fractal/volume.h"
#include "image/image_io.h"
#include "render/camera.h"
#include "render/renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <unistd.h>
#include <vector>

namespace hamilton::render {
namespace {

/// The classic set, c = (−0.291, −0.399, 0.339, 0.437), slice w; or any c.
FrameParams escapeScene(const Quatd& c, double w, int width, int height)
{
    FrameParams p;
    p.fractal.c = c;
    p.fractal.slice = w;
    p.fractal.surface = SurfaceMode::Escape;
    p.render.width = width;
    p.render.height = height;
    p.render.shadows = false;
    return p;
}

const Quatd kClassic(-0.291, -0.399, 0.339, 0.437);
const Quatd kDendrite(-0.2, 0.8, 0, 0);
const Quatd kRabbitBasilica(-0.56, 0.425, 0.325, -0.44); // scenes/hypercomplex.toml

TEST(EscapeRender, ZeroConstantHitsTheBallOfRadiusRToTheOneOver2N)
{
    // c = 0: z_N = p^(2^N), so K_N is the ball |p| ≤ R^(1/2^N) = 4^(1/1024) ≈ 1.001355.
    openvdb::initialize();
    FrameParams p = escapeScene(Quatd(0, 0, 0, 0), 0.0, 1, 1);
    p.volume.voxelSize = 3.0 / 128.0;
    p.camera.position = {-3, 0, 0};
    p.camera.lookAt = {0, 0, 0};
    const double h = p.volume.voxelSize;
    const double radius = std::pow(4.0, 1.0 / 1024.0);
    ASSERT_NEAR(radius, 1.001355, 1e-6);
    // Direct mode: the sign of s bisected to 1/100 voxel (or |s| < 1/200 voxel, and
    // |∇s| = 1 + ln r − ln R / 2^N = 1 here).
    const Framebuffer direct = renderFrame(p, nullptr);
    ASSERT_EQ(direct.at(Channel::A, 0, 0), 1.0f);
    EXPECT_NEAR(direct.at(Channel::Z, 0, 0), 3.0 - radius, 0.01 * h);
    EXPECT_NEAR(direct.at(Channel::NX, 0, 0), -1.0, 1e-3);
    // Volume: s = r (ln r − ln R / 2^N) sampled at voxel centres on the axis;
    // trilinear along it is linear in x, off by s'' h²/8 = h²/(8r) ≈ h/340 here.
    const fractal::Volume vol = fractal::buildVolume(p.fractal, p.volume);
    const Framebuffer fb = renderFrame(p, &vol);
    ASSERT_EQ(fb.at(Channel::A, 0, 0), 1.0f);
    EXPECT_NEAR(fb.at(Channel::Z, 0, 0), 3.0 - radius, 0.1 * h);
}

/// The closest approach to the origin of the ray's line in front of its origin
/// (world units; ∞ when the origin is behind it).
double closestApproach(const Ray& ray)
{
    const Vec3d o(ray.origin), d = normalize(Vec3d(ray.direction));
    const double t = -dot(o, d);
    return t > 0 ? length(o + d * t) : std::numeric_limits<double>::infinity();
}

TEST(EscapeRender, ZnPower40DirectSilhouetteIsTheUnitDisc)
{
    // z^40 + 0: K_N is the ball of radius r0 = 4^(1/40^10) = 1 + 10⁻¹⁶. Before the
    // freeze radius depended on the degree, orbits frozen at 10⁶ overflowed (|z|^40 up
    // to 10^240, |z|² to ∞) wherever |z| passed about 7·10³ before 10⁶: among them the
    // thin shell 1.0055 < |p| < 1.0095 (|p|^40 ≈ 1.3, then 6·10⁴), which read inside
    // and widened the silhouette (the shells farther out lie beyond the bounding sphere).
    // One sample per pixel, at its centre: the pixel is covered (alpha ≥ ½) exactly
    // when its ray passes within r0 of the origin, except where it passes within 1/10
    // voxel of r0 (the tracer's smallest step; the chord through that depth of the
    // ball is still 2 √(2 r0 h/10) ≈ 6 voxels, but bisection and grazing rays are
    // not asked to be that exact).
    openvdb::initialize();
    FrameParams p = escapeScene(Quatd(0, 0, 0, 0), 0.0, 128, 96);
    p.fractal.formula = Formula::Zn;
    p.fractal.power = 40;
    p.volume.voxelSize = 3.0 / 128.0;
    p.camera.position = {0, 0, -3.2};
    p.camera.lookAt = {0, 0, 0};
    const double h = p.volume.voxelSize;
    const double r0 = std::pow(4.0, std::pow(40.0, -10.0));
    const Framebuffer fb = renderFrame(p, nullptr);
    const Camera camera(p.camera, fb.width, fb.height);
    int covered = 0, expected = 0, near = 0, wrong = 0, both = 0, either = 0;
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x) {
            const bool ours = fb.at(Channel::A, x, y) >= 0.5f;
            const double b = closestApproach(camera.ray(x + 0.5, y + 0.5));
            const bool disc = b < r0;
            covered += ours;
            expected += disc;
            both += ours && disc;
            either += ours || disc;
            if (std::fabs(b - r0) < 0.1 * h) ++near;
            else wrong += ours != disc;
        }
    std::printf("  zn 40, c = 0: %d pixels covered, %d by the disc (%d within h/10 of its rim), IoU %.4f\n",
                covered, expected, near, double(both) / either);
    EXPECT_GT(expected, 4000);
    EXPECT_EQ(wrong, 0);
    // The ball's normal is radial. Inside orbits of z^40 underflow to 0 within a step or
    // two, so a hit's difference samples inside the ball read −∞ (ln 0): the gradient
    // must not become ∞/∞ there. The samples lie h/2 off the hit on each axis, so the
    // difference normal of the ball is radial to O(h/2) (a cos 5° bound, with room).
    int radial = 0, hits = 0;
    double worst = 1;
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x) {
            if (!(fb.at(Channel::A, x, y) > 0)) continue;
            const Vec3d n(fb.at(Channel::NX, x, y), fb.at(Channel::NY, x, y), fb.at(Channel::NZ, x, y));
            const Vec3d q(fb.at(Channel::PX, x, y), fb.at(Channel::PY, x, y), fb.at(Channel::PZ, x, y));
            const double c = dot(n, q) / std::max(1e-30, length(q));
            ++hits;
            radial += c > std::cos(5.0 * 3.14159265358979 / 180.0);
            worst = std::min(worst, c);
        }
    std::printf("  zn 40, c = 0: %d of %d hit normals within 5° of radial (worst cos %.4f)\n", radial, hits, worst);
    EXPECT_EQ(radial, hits);
}

/// Fraction of pixels on which the two frames disagree about coverage (alpha ≥ ½).
double alphaDisagreement(const Framebuffer& a, const Framebuffer& b)
{
    int differ = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x)
            differ += (a.at(Channel::A, x, y) >= 0.5f) != (b.at(Channel::A, x, y) >= 0.5f);
    return double(differ) / (double(a.width) * a.height);
}

TEST(EscapeRender, VolumeAndDirectModeAgreeOnCoverage)
{
    // The same surface two ways: the trilinear zero crossing of the 160³ volume's s
    // and the direct mode's root of the analytic s. They differ where a feature is
    // thinner than about a voxel (the grid cannot hold it) and on grazing silhouette
    // pixels; the issue asks for ≥ 99 % agreement.
    openvdb::initialize();
    struct Set {
        const char* name;
        Quatd c;
        double w;
    };
    for (const Set& set : {Set{"classic", kClassic, 0.0}, Set{"dendrite", kDendrite, 0.0},
                           Set{"classic w=0.2", kClassic, 0.2}}) {
        FrameParams p = escapeScene(set.c, set.w, 120, 90);
        p.volume.voxelSize = 3.0 / 160.0;
        const fractal::Volume vol = fractal::buildVolume(p.fractal, p.volume);
        const Framebuffer fromVolume = renderFrame(p, &vol);
        const Framebuffer direct = renderFrame(p, nullptr);
        const double d = alphaDisagreement(fromVolume, direct);
        std::printf("  %-14s volume vs direct: %.2f %% of pixels agree\n", set.name, 100.0 * (1.0 - d));
        EXPECT_LE(d, 0.01) << set.name;
    }
}

// --- POV-Ray ----------------------------------------------------------------------

/// Silhouette IoU of two coverage masks (row-major, 0/1).
double iou(const std::vector<char>& a, const std::vector<char>& b)
{
    size_t both = 0, either = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        both += a[i] && b[i];
        either += a[i] || b[i];
    }
    return either ? double(both) / double(either) : 1.0;
}

/// One POV-Ray comparison: the set as POV-Ray names it. `algebra` and `function` are
/// POV-Ray's keywords ("quaternion" / "hypercomplex"; "sqr", "cube", ...), written
/// into its scene as they are and mapped to our parameters by ourFractal().
struct PovCase {
    const char* name;
    const char* algebra;
    const char* function;
    Quatd c;
    double w;          ///< slice <0,0,0,1>, w
    int maxIteration;  ///< POV-Ray's max_iteration M, and our max_iterations under "pov"
    bool fromVolume;   ///< also compare the silhouette of a 512³ volume
    bool checkMirror;
};

/// POV-Ray 3.7's julia_fractal of `k` (how POV-Ray decides "inside" is in
/// core/convention.h; `precision` only sets its march's smallest step, 1/400 world
/// units here: a sixth of a pixel at 200×150, before it bisects the crossing).
std::string povScene(const PovCase& k, int width, int height)
{
    // POV-Ray's camera is left-handed and its `angle` horizontal: `right −x·aspect`
    // mirrors its x so that world +x is on the image's left as in ours (checked below
    // on the asymmetric classic set), and the angle is our 40° vertical fov made
    // horizontal. No light falloff matters: the silhouette is POV-Ray's alpha (+UA).
    const double aspect = double(width) / double(height);
    const double hfov = 2.0 * std::atan(std::tan(20.0 * M_PI / 180.0) * aspect) * 180.0 / M_PI;
    char buf[2048];
    std::snprintf(buf, sizeof buf,
                  "#version 3.7;\n"
                  "global_settings { assumed_gamma 1.0 }\n"
                  "camera { perspective location <0,0,-3.2> look_at <0,0,0> up y right -x*%.9f angle %.9f }\n"
                  "light_source { <3,4,-5> color rgb 1 }\n"
                  "julia_fractal { <%.9g,%.9g,%.9g,%.9g> %s %s max_iteration %d precision 400\n"
                  "  slice <0,0,0,1>, %.9g\n"
                  "  pigment { color rgb <0.9,0.6,0.3> } finish { ambient 0.1 diffuse 0.8 } }\n",
                  aspect, hfov, k.c.w, k.c.x, k.c.y, k.c.z, k.algebra, k.function, k.maxIteration, k.w);
    return buf;
}

/// Our escape-mode frame of `k` under convention = "pov" with POV-Ray's own M.
FrameParams ourFrame(const PovCase& k, int width, int height)
{
    FrameParams p = escapeScene(k.c, k.w, width, height);
    p.fractal.convention = Convention::Pov;
    p.fractal.maxIterations = k.maxIteration;
    const std::string algebra = k.algebra, function = k.function;
    EXPECT_TRUE(algebra == "quaternion" || algebra == "hypercomplex") << k.name << ": no such algebra";
    p.fractal.algebra = algebra == "hypercomplex" ? Algebra::Hypercomplex : Algebra::Quaternion;
    // Only sqr here: POV-Ray 3.7's hypercomplex cube iterates z² (its
    // HypercomplexZ3FractalRules::Iterate calls HSqr), so ours, a true z³, is tested
    // against the mathematics instead (tests/fractal/hypercomplex_test.cpp).
    EXPECT_TRUE(function == "sqr" || (function == "cube" && algebra == "quaternion"))
        << k.name << ": not compared with POV-Ray";
    p.fractal.formula = function == "cube" ? Formula::Z3 : Formula::Z2;
    return p;
}

std::vector<char> coverage(const Framebuffer& f, bool mirror = false)
{
    std::vector<char> m(size_t(f.width) * f.height);
    for (int y = 0; y < f.height; ++y)
        for (int x = 0; x < f.width; ++x)
            m[size_t(y) * f.width + x] = f.at(Channel::A, mirror ? f.width - 1 - x : x, y) >= 0.5f;
    return m;
}

TEST(EscapeRender, SilhouettesMatchPovRay)
{
    if (access("/usr/bin/povray", X_OK) != 0) GTEST_SKIP() << "povray not installed (Debian povray)";
    openvdb::initialize();
    const int width = 200, height = 150;
    char dirTemplate[] = "/tmp/hamilton_povray_escape_XXXXXX";
    ASSERT_NE(mkdtemp(dirTemplate), nullptr);
    const std::string dir = dirTemplate;
    // At M = 10 the sets have nearly converged, so the conventions differ little; at
    // M = 5 a mismatched one is far off. Volumes are 512³ (the default voxel). The
    // z³ volumes at M = 8 and 4: before needsDouble counted the growth of |z'| after
    // escape (julia_batch.cpp), the escape-mode z³ volume held spurious shells outside
    // the set from N = 4 on, where the float kernel's |z'|² overflowed.
    const PovCase cases[] = {
        {"classic", "quaternion", "sqr", kClassic, 0.0, 10, true, true},
        {"dendrite", "quaternion", "sqr", kDendrite, 0.0, 10, false, false},
        {"classic_w0.2", "quaternion", "sqr", kClassic, 0.2, 10, false, false},
        {"classic_M5", "quaternion", "sqr", kClassic, 0.0, 5, true, false},
        {"classic_cube", "quaternion", "cube", kClassic, 0.0, 8, true, false},
        {"classic_cube_M4", "quaternion", "cube", kClassic, 0.0, 4, true, false},
        // POV-Ray's hypercomplex algebra (R = 4 for it): the shipped scene's c, a
        // rabbit × basilica (scenes/hypercomplex.toml), and the classic c.
        {"hyper_rabbit", "hypercomplex", "sqr", kRabbitBasilica, 0.0, 10, true, false},
        {"hyper_classic_M6", "hypercomplex", "sqr", kClassic, 0.1, 6, true, false},
    };
    // Measured (the printout; README, "Matching POV-Ray"): direct 0.9957 (the z³ at
    // M = 8, where our tracer steps over some 0.02–0.05 thick sheets that POV-Ray
    // finds) to 1.0000, volumes 0.9979 (classic, M = 10) to 1.0000; hypercomplex sqr
    // direct 0.9963–0.9967, volumes 0.9956–0.9963. The unmatched
    // reading (R = 4, N = M) scores lower on every row and below 0.995 at M ≤ 5.
    constexpr double kMinIoU = 0.995;
    bool allPassed = true;
    for (const PovCase& k : cases) {
        const std::string scene = dir + "/" + k.name + ".pov";
        std::ofstream(scene) << povScene(k, width, height);
        // Debian's povray.conf restricts writes to the working directory: run there.
        const std::string cmd = "cd '" + dir + "' && povray +I" + k.name + ".pov +O" + k.name +
                                ".png +W" + std::to_string(width) + " +H" + std::to_string(height) +
                                " -A +UA +FN +WT2 -D -V -GA >/dev/null 2>&1";
        ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
        const image::FloatImage pov = image::readImage(dir + "/" + k.name + ".png");
        ASSERT_EQ(pov.width, width);
        ASSERT_EQ(pov.height, height);
        const int alpha = pov.channelIndex("A");
        ASSERT_GE(alpha, 0) << "POV-Ray wrote no alpha (+UA)";
        std::vector<char> b(size_t(width) * height);
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) b[size_t(y) * width + x] = pov.at(x, y, alpha) >= 0.5f;

        FrameParams p = ourFrame(k, width, height);
        const Framebuffer ours = renderFrame(p, nullptr);
        // Hamilton's convention with the same numbers instead (R = 4, N = M): it matters.
        FrameParams unmatchedParams = p;
        unmatchedParams.fractal.convention = Convention::Hamilton;
        const Framebuffer unmatched = renderFrame(unmatchedParams, nullptr);

        const std::vector<char> a = coverage(ours);
        const double score = iou(a, b), other = iou(coverage(unmatched), b);
        double volumeScore = -1;
        if (k.fromVolume) {
            const fractal::Volume vol = fractal::buildVolume(p.fractal, p.volume);
            volumeScore = iou(coverage(renderFrame(p, &vol)), b);
        }
        size_t covered = 0;
        for (char v : b) covered += v;
        char volumeText[16] = "-";
        if (k.fromVolume) std::snprintf(volumeText, sizeof volumeText, "%.4f", volumeScore);
        std::printf("  %-15s IoU vs POV-Ray: direct %.4f, 512^3 volume %s (R = 4, N = %d: %.4f), "
                    "POV-Ray covers %.1f %%\n",
                    k.name, score, volumeText, k.maxIteration, other, 100.0 * double(covered) / double(b.size()));
        EXPECT_GT(covered, b.size() / 20) << k.name << ": the set should fill part of the frame";
        EXPECT_GE(score, kMinIoU) << k.name << " (images kept in " << dir << ")";
        EXPECT_GT(score, other) << k.name << ": the matched convention should fit best";
        allPassed = allPassed && score >= kMinIoU;
        if (k.fromVolume) {
            EXPECT_GE(volumeScore, kMinIoU) << k.name << " from the volume (images kept in " << dir << ")";
            allPassed = allPassed && volumeScore >= kMinIoU;
        }
        if (k.checkMirror) {
            const double mirrored = iou(coverage(ours, true), b);
            EXPECT_LT(mirrored, score - 0.05) << "the POV-Ray view is mirrored";
        }
    }
    if (allPassed) std::filesystem::remove_all(dir);
}

} // namespace
} // namespace hamilton::render
