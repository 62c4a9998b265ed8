// The escape-mode surface (fractal.surface = "escape", issue 8) in the renderer: the
// direct mode's root on the c = 0 ball, the volume path against the direct mode on
// three sets, and our silhouettes against POV-Ray 3.7's julia_fractal (an independent
// renderer of the same set; skipped when /usr/bin/povray is absent).

#include "fractal/volume.h"
#include "image/image_io.h"
#include "render/renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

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

/// How POV-Ray 3.7's julia_fractal decides "inside" (source/core/math/quaternion.cpp
/// and source/core/shape/fractal.cpp), and how we match it:
/// - Iterate(): for i = 1..M it first tests |z_{i−1}|² > Exit_Value and only then
///   iterates, so a point is inside when |z_k|² ≤ Exit_Value for k = 0..M−1; z_M is
///   computed but never tested. Ours is inside when |z_k| ≤ R for k = 1..N: so our
///   N = M − 1.
/// - Compute_BBox(), quaternions: R = min(1 + |c| + 1e-7, 2), Exit_Value = R² + 1e-7
///   (not a fixed 4: the bailout depends on c; for c = 0 the object is the unit
///   ball), and the bounding sphere has radius R. R ≥ r_b (the root of r² − r = |c|)
///   beyond which orbits grow, so its k = 0 test and its sphere are implied: such a
///   point escapes at step 1 in ours too.
/// - The surface is found by stepping its distance estimate, at least 1/precision,
///   then bisecting the inside test: with precision 400 that is 0.0025 world units,
///   a sixth of a pixel at 200×150.
/// Measured at 200×150 (the test prints them): IoU 0.9998–1.0000 on all four sets;
/// our defaults (R = 4, N = M) give 0.997–0.9996 at M = 10 (nearly converged sets)
/// but 0.967 at M = 5; the x-mirrored image 0.27–0.53 (the view is not mirrored).
double povBailout(const Quatd& c)
{
    const double tolerance = 1e-7; // Fractal_Tolerance
    const double r = std::min(1.0 + std::sqrt(normSquared(c)) + tolerance, 2.0);
    return std::sqrt(r * r + tolerance);
}

std::string povScene(const Quatd& c, double w, int width, int height, int maxIteration)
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
                  "julia_fractal { <%.9g,%.9g,%.9g,%.9g> quaternion sqr max_iteration %d precision 400\n"
                  "  slice <0,0,0,1>, %.9g\n"
                  "  pigment { color rgb <0.9,0.6,0.3> } finish { ambient 0.1 diffuse 0.8 } }\n",
                  aspect, hfov, c.w, c.x, c.y, c.z, maxIteration, w);
    return buf;
}

TEST(EscapeRender, SilhouettesMatchPovRay)
{
    if (access("/usr/bin/povray", X_OK) != 0) GTEST_SKIP() << "povray not installed (Debian povray)";
    const int width = 200, height = 150;
    char dirTemplate[] = "/tmp/hamilton_povray_escape_XXXXXX";
    ASSERT_NE(mkdtemp(dirTemplate), nullptr);
    const std::string dir = dirTemplate;
    struct Set {
        const char* name;
        Quatd c;
        double w;
        int povIterations; ///< POV-Ray's max_iteration M
        bool checkMirror;
    };
    // At M = 10 the sets have nearly converged, so the conventions differ little; at
    // M = 5 a mismatched one is far off.
    // Measured 0.9998–1.0000 (see povBailout). The unmatched convention (R = 4,
    // N = M) scores 0.9975–0.9996 at M = 10 and 0.967 at M = 5: it fails 0.999 on
    // three sets (0.985 let it pass on three), and the check that the matched
    // convention fits best catches it on the fourth.
    constexpr double kMinIoU = 0.999;
    bool allPassed = true;
    for (const Set& set : {Set{"classic", kClassic, 0.0, 10, true}, Set{"dendrite", kDendrite, 0.0, 10, false},
                           Set{"classic_w0.2", kClassic, 0.2, 10, false},
                           Set{"classic_M5", kClassic, 0.0, 5, false}}) {
        const int povIterations = set.povIterations;
        const std::string scene = dir + "/" + set.name + ".pov";
        std::ofstream(scene) << povScene(set.c, set.w, width, height, povIterations);
        // Debian's povray.conf restricts writes to the working directory: run there.
        const std::string cmd = "cd '" + dir + "' && povray +I" + set.name + ".pov +O" + set.name +
                                ".png +W" + std::to_string(width) + " +H" + std::to_string(height) +
                                " -A +UA +FN +WT2 -D -V -GA >/dev/null 2>&1";
        ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
        const image::FloatImage pov = image::readImage(dir + "/" + set.name + ".png");
        ASSERT_EQ(pov.width, width);
        ASSERT_EQ(pov.height, height);
        const int alpha = pov.channelIndex("A");
        ASSERT_GE(alpha, 0) << "POV-Ray wrote no alpha (+UA)";

        FrameParams p = escapeScene(set.c, set.w, width, height);
        p.fractal.bailout = povBailout(set.c);
        p.fractal.maxIterations = povIterations - 1;  // z_M is never tested there
        const Framebuffer ours = renderFrame(p, nullptr);
        // Our defaults (R = 4, N = M) instead, for comparison: the conventions matter.
        p.fractal.bailout = 4.0;
        p.fractal.maxIterations = povIterations;
        const Framebuffer unmatched = renderFrame(p, nullptr);

        std::vector<char> a(size_t(width) * height), b(a.size()), mirrored(a.size()), other(a.size());
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) {
                const size_t i = size_t(y) * width + x;
                a[i] = ours.at(Channel::A, x, y) >= 0.5f;
                mirrored[i] = ours.at(Channel::A, width - 1 - x, y) >= 0.5f;
                other[i] = unmatched.at(Channel::A, x, y) >= 0.5f;
                b[i] = pov.at(x, y, alpha) >= 0.5f;
            }
        const double score = iou(a, b);
        size_t covered = 0;
        for (char v : b) covered += v;
        std::printf("  %-14s IoU vs POV-Ray: %.4f (mirrored: %.4f; R = 4, N = %d: %.4f), POV-Ray covers %.1f %%\n",
                    set.name, score, iou(mirrored, b), povIterations, iou(other, b),
                    100.0 * double(covered) / double(b.size()));
        EXPECT_GT(covered, b.size() / 20) << set.name << ": the set should fill part of the frame";
        EXPECT_GE(score, kMinIoU) << set.name << " (images kept in " << dir << ")";
        EXPECT_GT(score, iou(other, b)) << set.name << ": the matched convention should fit best";
        allPassed = allPassed && score >= kMinIoU;
        if (set.checkMirror) {
            EXPECT_LT(iou(mirrored, b), score - 0.05) << "the POV-Ray view is mirrored";
        }
    }
    if (allPassed) std::filesystem::remove_all(dir);
}

} // namespace
} // namespace hamilton::render
