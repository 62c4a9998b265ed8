// Tests of the comparison library behind `hamilton diff`: known perturbations give
// known statistics, thresholds at their exact boundaries, non-finite values, the
// messages of incomparable inputs, SSIM against Wang et al.'s formula, and the
// image and report I/O.

#include "image/compare.h"
#include "image/image_io.h"
#include "image/report.h"
#include "util/format.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

using namespace hamilton;
using namespace hamilton::image;

namespace {

constexpr int kW = 160, kH = 120;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Grey 0.5 RGBA image, A = 1.
FloatImage grey()
{
    FloatImage image(kW, kH, {"R", "G", "B", "A"}, 0.5f);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) image.at(x, y, 3) = 1.0f;
    return image;
}

/// grey() with R += 0.125 on the left quarter (x < 40): 4800 of 19200 pixels, 25 %.
/// 0.5 + 0.125 is exact in float, so every error is exactly 0.125.
FloatImage perturbed()
{
    FloatImage image = grey();
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW / 4; ++x) image.at(x, y, 0) += 0.125f;
    return image;
}

CompareOptions withThresholds(double fail, double failPercent, double warn, double warnPercent)
{
    CompareOptions o;
    o.thresholds.fail = fail;
    o.thresholds.failPercent = failPercent;
    o.thresholds.warn = warn;
    o.thresholds.warnPercent = warnPercent;
    return o;
}

std::string tempDir(const std::string& name)
{
    const auto dir = std::filesystem::temp_directory_path() / ("hamilton_compare_test_" + name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir.string();
}

} // namespace

TEST(Compare, IdenticalImagesHaveZeroErrorAndPass)
{
    const Comparison c = compareImages(perturbed(), perturbed(), {});
    EXPECT_EQ(c.verdict, Verdict::Pass);
    EXPECT_EQ(c.all.mean, 0.0);
    EXPECT_EQ(c.all.rms, 0.0);
    EXPECT_EQ(c.all.max, 0.0);
    EXPECT_EQ(c.all.maxX, -1);
    EXPECT_EQ(c.all.psnr, kInf);
    EXPECT_EQ(c.all.failPixels, 0u);
    EXPECT_DOUBLE_EQ(c.ssim, 1.0);
    EXPECT_EQ(c.reason, "max error 0, 0 pixels over --warn 1e-06, 0 over --fail 1e-06");
}

TEST(Compare, KnownPerturbationGivesKnownStatistics)
{
    const Comparison c = compareImages(grey(), perturbed(), {});
    ASSERT_EQ(c.channels.size(), 4u);
    const ErrorStats& r = c.channels[0];
    EXPECT_EQ(r.name, "R");
    // A quarter of the values are off by 0.125: mean 0.125/4, MSE 0.125²/4.
    EXPECT_DOUBLE_EQ(r.mean, 0.03125);
    EXPECT_DOUBLE_EQ(r.rms, 0.0625);
    EXPECT_EQ(r.max, 0.125);
    EXPECT_EQ(r.maxX, 0);
    EXPECT_EQ(r.maxY, 0);
    EXPECT_NEAR(r.psnr, 10 * std::log10(1 / 0.00390625), 1e-12);  // 24.0824 dB
    EXPECT_EQ(r.failPixels, 4800u);
    EXPECT_DOUBLE_EQ(r.failPercent, 25.0);
    EXPECT_EQ(r.warnPixels, 4800u);
    for (int k = 1; k < 4; ++k) {
        EXPECT_EQ(c.channels[k].max, 0.0) << c.channels[k];
        EXPECT_EQ(c.channels[k].psnr, kInf);
    }
    // Layer RGBA (and all): four channels, one of them perturbed.
    ASSERT_EQ(c.layers.size(), 1u);
    const ErrorStats& layer = c.layers[0];
    EXPECT_EQ(layer.name, "RGBA");
    EXPECT_DOUBLE_EQ(layer.mean, 0.03125 / 4);
    EXPECT_DOUBLE_EQ(layer.rms, 0.03125);                       // sqrt(0.125² / 16)
    EXPECT_NEAR(layer.psnr, 10 * std::log10(1024.0), 1e-12);    // 30.103 dB
    EXPECT_EQ(layer.failPixels, 4800u);
    EXPECT_EQ(layer.maxChannel, "R");
    EXPECT_DOUBLE_EQ(c.all.mean, layer.mean);
    EXPECT_EQ(c.verdict, Verdict::Fail);
    EXPECT_EQ(c.reason, "4800 pixels (25%) over --fail 1e-06, more than --failpercent 0");
    // The error map holds 0.125 on the quarter and 0 elsewhere.
    EXPECT_EQ(c.errorMap[size_t(5) * kW + 39], 0.125f);
    EXPECT_EQ(c.errorMap[size_t(5) * kW + 40], 0.0f);
}

TEST(Compare, TheSummaryRowAveragesColorNotTheDepthBackground)
{
    // A frame's R, G, B, A and Z, where B's surface grew by the left quarter's
    // column x = 0 (A's depth there is the background, FLT_MAX) and its Z is 0.5
    // nearer on the rest of the quarter, and R is 0.125 brighter on the quarter.
    const float far = std::numeric_limits<float>::max();
    FloatImage a(kW, kH, {"R", "G", "B", "A", "Z"}, 0.5f);
    for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kW; ++x) a.at(x, y, 4) = 2.0f;
        a.at(0, y, 4) = far;
    }
    FloatImage b = a;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW / 4; ++x) {
            b.at(x, y, 0) += 0.125f;
            b.at(x, y, 4) = 1.5f;
        }
    const Comparison c = compareImages(a, b, {});
    // Every channel: the verdict's maximum is the background difference, in Z.
    EXPECT_EQ(c.all.max, double(far) - 1.5);
    EXPECT_EQ(c.all.maxChannel, "Z");
    EXPECT_EQ(c.all.failPixels, 4800u);
    // Mean, RMS and PSNR: those of the colour layer (30.103 dB), not -737 dB.
    EXPECT_EQ(c.all.averaged, (std::vector<std::string>{"R", "G", "B", "A"}));
    EXPECT_DOUBLE_EQ(c.all.mean, 0.03125 / 4);
    EXPECT_DOUBLE_EQ(c.all.rms, 0.03125);
    EXPECT_NEAR(c.all.psnr, 10 * std::log10(1024.0), 1e-12);
    EXPECT_EQ(c.all.backgroundValues, 0u);
    ASSERT_EQ(c.layers.size(), 2u);
    EXPECT_LT(c.layers[1].psnr, -700.0); // the Z row itself keeps every value

    // Depth alone: over Z without the 120 background values; 4680 of the other
    // 19080 values are 0.5 apart.
    CompareOptions z;
    z.channels = {"Z"};
    const Comparison d = compareImages(a, b, z);
    EXPECT_EQ(d.all.averaged, (std::vector<std::string>{"Z"}));
    EXPECT_EQ(d.all.backgroundValues, std::size_t(kH));
    EXPECT_DOUBLE_EQ(d.all.mean, 0.5 * 4680 / 19080);
    EXPECT_DOUBLE_EQ(d.all.rms, std::sqrt(0.25 * 4680 / 19080));
    EXPECT_NEAR(d.all.psnr, 10 * std::log10(19080 / (0.25 * 4680)), 1e-12);
    EXPECT_EQ(d.all.max, double(far) - 1.5);
    EXPECT_EQ(d.verdict, Verdict::Fail);
}

TEST(Compare, ColorChannels)
{
    for (const char* name : {"R", "G", "B", "A", "Y", "albedo.R", "diffuse.A"}) EXPECT_TRUE(isColorChannel(name)) << name;
    for (const char* name : {"Z", "N.X", "P.Y", "iterations.Y", "RGB", "N.Y"}) EXPECT_FALSE(isColorChannel(name)) << name;
}

TEST(Compare, MaximumIsTheFirstInScanOrder)
{
    FloatImage b = grey();
    b.at(7, 3, 1) = 0.75f;   // G, error 0.25
    b.at(2, 9, 2) = 0.75f;   // B, same error, later row
    const Comparison c = compareImages(grey(), b, {});
    EXPECT_EQ(c.all.max, 0.25);
    EXPECT_EQ(c.all.maxX, 7);
    EXPECT_EQ(c.all.maxY, 3);
    EXPECT_EQ(c.all.maxChannel, "G");
    EXPECT_EQ(c.all.failPixels, 2u);
}

TEST(Compare, FailThresholdBoundary)
{
    // An error equal to --fail does not fail; just below it, every perturbed pixel fails.
    Comparison atBoundary = compareImages(grey(), perturbed(), withThresholds(0.125, 0, 0.125, 0));
    EXPECT_EQ(atBoundary.all.failPixels, 0u);
    EXPECT_EQ(atBoundary.verdict, Verdict::Pass);
    Comparison below = compareImages(grey(), perturbed(), withThresholds(std::nextafter(0.125, 0.0), 0, 0.125, 0));
    EXPECT_EQ(below.all.failPixels, 4800u);
    EXPECT_EQ(below.verdict, Verdict::Fail);
}

TEST(Compare, FailPercentBoundary)
{
    // 25 % fail: --failpercent 25 allows it, anything less does not.
    Comparison allowed = compareImages(grey(), perturbed(), withThresholds(0.1, 25, 1, 0));
    EXPECT_EQ(allowed.verdict, Verdict::Pass) << allowed.reason;
    Comparison over = compareImages(grey(), perturbed(), withThresholds(0.1, std::nextafter(25.0, 0.0), 1, 0));
    EXPECT_EQ(over.verdict, Verdict::Fail);
    EXPECT_EQ(over.reason, "4800 pixels (25%) over --fail 0.1, more than --failpercent 25");
}

TEST(Compare, WarnIsReturnedWhenItApplies)
{
    // Nothing fails (fail 1), 25 % warn (warn 0.1): warn unless --warnpercent allows 25 %.
    Comparison warned = compareImages(grey(), perturbed(), withThresholds(1, 0, 0.1, 24.5));
    EXPECT_EQ(warned.verdict, Verdict::Warn);
    EXPECT_EQ(warned.reason, "4800 pixels (25%) over --warn 0.1, more than --warnpercent 24.5");
    Comparison allowed = compareImages(grey(), perturbed(), withThresholds(1, 0, 0.1, 25));
    EXPECT_EQ(allowed.verdict, Verdict::Pass);
}

TEST(Compare, HardThresholds)
{
    CompareOptions o = withThresholds(1, 0, 1, 0);
    o.thresholds.hardFail = 0.125;  // equal: passes
    EXPECT_EQ(compareImages(grey(), perturbed(), o).verdict, Verdict::Pass);
    o.thresholds.hardFail = 0.12;
    Comparison c = compareImages(grey(), perturbed(), o);
    EXPECT_EQ(c.verdict, Verdict::Fail);
    EXPECT_EQ(c.reason, "max error 0.125 at (0,0) in R over --hardfail 0.12");
    o.thresholds.hardFail = kInf;
    o.thresholds.hardWarn = 0.12;
    c = compareImages(grey(), perturbed(), o);
    EXPECT_EQ(c.verdict, Verdict::Warn);
    EXPECT_EQ(c.reason, "max error 0.125 at (0,0) in R over --hardwarn 0.12");
}

TEST(Compare, NonFiniteValues)
{
    const float inf = std::numeric_limits<float>::infinity();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    EXPECT_EQ(valueError(inf, inf), 0.0);
    EXPECT_EQ(valueError(-inf, -inf), 0.0);
    EXPECT_EQ(valueError(nan, nan), 0.0);
    EXPECT_EQ(valueError(inf, -inf), kInf);
    EXPECT_EQ(valueError(inf, 3.0f), kInf);
    EXPECT_EQ(valueError(nan, 0.0f), kInf);
    EXPECT_EQ(valueError(0.25f, 1.0f), 0.75);

    // A depth background of +inf on both sides compares equal.
    FloatImage a(16, 16, {"Z"}, inf), b(16, 16, {"Z"}, inf);
    EXPECT_EQ(compareImages(a, b, {}).verdict, Verdict::Pass);
    b.at(3, 4, 0) = 2.0f;
    const Comparison c = compareImages(a, b, {});
    EXPECT_EQ(c.all.max, kInf);
    EXPECT_EQ(c.all.maxX, 3);
    EXPECT_EQ(c.all.failPixels, 1u);
    EXPECT_EQ(c.verdict, Verdict::Fail);
}

TEST(Compare, SizeMismatchMessage)
{
    FloatImage big(320, 240, {"R", "G", "B", "A"});
    try {
        compareImages(grey(), big, {}, "a.exr", "b.exr");
        FAIL() << "no exception";
    } catch (const IncomparableError& e) {
        EXPECT_STREQ(e.what(), "cannot compare: a.exr is 160x120, b.exr is 320x240");
        EXPECT_EQ(e.reason(), "a.exr is 160x120, b.exr is 320x240");
    }
}

TEST(Compare, ChannelMismatchMessages)
{
    FloatImage rgbz(kW, kH, {"R", "G", "B", "Z"});
    FloatImage rgbn(kW, kH, {"R", "G", "B", "N.X"});
    try {
        compareImages(rgbz, rgbn, {}, "a.exr", "b.exr");
        FAIL() << "no exception";
    } catch (const IncomparableError& e) {
        EXPECT_STREQ(e.what(), "cannot compare: channels differ: only in a.exr: Z; only in b.exr: N.X");
    }
    CompareOptions o;
    o.channels = {"R", "N"};
    try {
        compareImages(rgbn, rgbz, o, "a.exr", "b.exr");
        FAIL() << "no exception";
    } catch (const IncomparableError& e) {
        EXPECT_STREQ(e.what(), "cannot compare: channel N is not in b.exr");
    }
    // Selected channels need not be the whole set.
    o.channels = {"R", "G"};
    const Comparison c = compareImages(rgbz, rgbn, o);
    ASSERT_EQ(c.channels.size(), 2u);
    EXPECT_EQ(c.verdict, Verdict::Pass);
}

TEST(Compare, LayersGroupChannelsByPrefix)
{
    EXPECT_EQ(layerOf("R"), "RGBA");
    EXPECT_EQ(layerOf("A"), "RGBA");
    EXPECT_EQ(layerOf("Z"), "Z");
    EXPECT_EQ(layerOf("N.X"), "N");
    EXPECT_EQ(layerOf("albedo.R"), "albedo");
    EXPECT_EQ(layerOf("a.b.c"), "a.b");

    FloatImage a(kW, kH, {"R", "G", "B", "A", "Z", "N.X", "N.Y", "N.Z"}, 0.0f);
    FloatImage b = a;
    for (int y = 0; y < kH; ++y) b.at(0, y, 6) = 0.5f;  // N.Y, one column
    CompareOptions o;
    o.channels = {"N"};  // a layer name selects its channels
    const Comparison c = compareImages(a, b, o);
    ASSERT_EQ(c.channels.size(), 3u);
    ASSERT_EQ(c.layers.size(), 1u);
    EXPECT_EQ(c.layers[0].name, "N");
    EXPECT_EQ(c.layers[0].channels, (std::vector<std::string>{"N.X", "N.Y", "N.Z"}));
    EXPECT_EQ(c.layers[0].failPixels, size_t(kH));
    EXPECT_DOUBLE_EQ(c.layers[0].mean, 0.5 * kH / (3.0 * kW * kH));
    EXPECT_TRUE(std::isnan(c.ssim));  // no R, G, B compared
    const Comparison full = compareImages(a, b, {});
    ASSERT_EQ(full.layers.size(), 3u);
    EXPECT_EQ(full.layers[0].name, "RGBA");
    EXPECT_EQ(full.layers[1].name, "Z");
    EXPECT_EQ(full.layers[2].name, "N");
    EXPECT_EQ(full.layers[0].max, 0.0);
    EXPECT_EQ(full.all.failPixels, size_t(kH));
}

TEST(Ssim, IdenticalIsOne)
{
    std::vector<float> x(size_t(kW) * kH);
    for (size_t i = 0; i < x.size(); ++i) x[i] = float((i * 7919) % 101) / 100.0f;
    EXPECT_NEAR(meanSsim(x, x, kW, kH), 1.0, 1e-12);
}

TEST(Ssim, ConstantOffsetMatchesWangFormula)
{
    // Constant images a and a + c: σx = σy = σxy = 0, so SSIM is the luminance term
    // (2 μx μy + C1) / (μx² + μy² + C1) at every window, C1 = (0.01)².
    const double a = 0.5, c = 0.1, C1 = 1e-4;
    std::vector<float> x(size_t(kW) * kH, float(a)), y(size_t(kW) * kH, float(a + c));
    const double ax = double(float(a)), ay = double(float(a + c));
    const double expected = (2 * ax * ay + C1) / (ax * ax + ay * ay + C1);  // 0.98361
    EXPECT_NEAR(meanSsim(x, y, kW, kH), expected, 1e-9);
    EXPECT_NEAR(meanSsim(y, x, kW, kH), expected, 1e-9);  // symmetric in x and y
}

TEST(Ssim, OffsetOfATexturePreservesStructure)
{
    // A checkerboard 0.5 ± 0.05 and the same plus 0.1: σy = σx and σxy = σx², so the
    // contrast-structure factor is exactly 1. The window means are 0.5 ± 0.05 S with
    // S = (Σ g(u) (−1)^u)² ≈ 1e-10 for the σ = 1.5 Gaussian (its response at the
    // Nyquist frequency), so SSIM is the luminance factor of 0.5 against 0.6.
    std::vector<float> x(size_t(kW) * kH), y(x.size());
    for (int j = 0; j < kH; ++j)
        for (int i = 0; i < kW; ++i) {
            x[size_t(j) * kW + i] = 0.5f + 0.05f * float((i + j) % 2 ? 1 : -1);
            y[size_t(j) * kW + i] = x[size_t(j) * kW + i] + 0.1f;
        }
    EXPECT_NEAR(meanSsim(x, y, kW, kH), 0.6001 / 0.6101, 1e-5);
    // Inverting the texture about its mean keeps the means but flips the structure:
    // σxy = −σx², so the factor is (C2 − 2σx²) / (2σx² + C2) with σx² = 0.0025.
    for (size_t i = 0; i < x.size(); ++i) y[i] = 1.0f - x[i];
    const double C2 = 0.03 * 0.03, v = 0.0025;
    EXPECT_NEAR(meanSsim(x, y, kW, kH), (C2 - 2 * v) / (2 * v + C2), 1e-4);
}

TEST(Ssim, SmallImagesAreNotMeasured)
{
    std::vector<float> x(100, 0.5f);
    EXPECT_TRUE(std::isnan(meanSsim(x, x, 10, 10)));
}

TEST(Ssim, ComparisonUsesLuminanceOfRgb)
{
    FloatImage a(kW, kH, {"R", "G", "B"}, 0.5f), b(kW, kH, {"R", "G", "B"}, 0.6f);
    const Comparison c = compareImages(a, b, {});
    const double ya = 0.5, yb = 0.6;  // luminance weights sum to 1
    EXPECT_NEAR(c.ssim, (2 * ya * yb + 1e-4) / (ya * ya + yb * yb + 1e-4), 1e-6);
}

TEST(HeatMap, ZeroIsDarkAndScaleIsBrightest)
{
    const Comparison c = compareImages(grey(), perturbed(), {});
    EXPECT_EQ(heatScales(c), std::vector<double>{0.125});
    const FloatImage h = heatMap(c, heatScales(c));
    ASSERT_EQ(h.channels.size(), 3u);
    // Inferno runs from near black (0) to light yellow (1).
    EXPECT_LT(h.at(100, 10, 0) + h.at(100, 10, 1) + h.at(100, 10, 2), 0.05f);
    EXPECT_GT(h.at(10, 10, 0), 0.95f);
    EXPECT_GT(h.at(10, 10, 1), 0.95f);
    // Identical images: scale 1 and a uniformly dark map.
    const Comparison same = compareImages(grey(), grey(), {});
    EXPECT_EQ(heatScales(same), std::vector<double>{1.0});
    const FloatImage dark = heatMap(same, heatScales(same));
    ASSERT_EQ(dark.width, kW);
    ASSERT_EQ(dark.height, kH);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            ASSERT_LT(dark.at(x, y, 0) + dark.at(x, y, 1) + dark.at(x, y, 2), 0.05f) << x << "," << y;
}

/// A render-like pair: RGBA and Z, Z = FLT_MAX (the far-depth background) where no
/// ray hit. A hits on x < 80, B on x < 84 (a silhouette 4 pixels wider); where both
/// hit, B's Z is 2 + 0.25 on rows y < 10 and R is 0.01 brighter on rows 50-59.
std::pair<FloatImage, FloatImage> depthPair()
{
    const float far = std::numeric_limits<float>::max();
    FloatImage a(kW, kH, {"R", "G", "B", "A", "Z"}, 0.0f);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const bool hit = x < 80;
            for (int c = 0; c < 4; ++c) a.at(x, y, c) = hit ? 0.5f : 0.0f;
            a.at(x, y, 4) = hit ? 2.0f : far;
        }
    FloatImage b = a;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < 84; ++x) {
            for (int c = 0; c < 4; ++c) b.at(x, y, c) = 0.5f;
            b.at(x, y, 4) = y < 10 ? 2.25f : 2.0f;
            if (y >= 50 && y < 60 && x < 80) b.at(x, y, 0) = 0.5f + 0.01f;
        }
    return {a, b};
}

TEST(HeatMap, EachLayerScaledOverFiniteNonBackgroundValues)
{
    EXPECT_TRUE(isBackgroundValue(std::numeric_limits<float>::max()));
    EXPECT_TRUE(isBackgroundValue(-std::numeric_limits<float>::infinity()));
    EXPECT_TRUE(isBackgroundValue(std::nanf("")));
    EXPECT_FALSE(isBackgroundValue(3.0e38f));
    const auto [a, b] = depthPair();
    const Comparison c = compareImages(a, b, {});
    ASSERT_EQ(c.layers.size(), 2u);
    EXPECT_EQ(c.layers[1].name, "Z");
    // The statistics keep the raw error (FLT_MAX − 2 on the silhouette) ...
    EXPECT_EQ(c.layers[1].max, double(std::numeric_limits<float>::max()) - 2.0);
    // ... the scales do not: Z's is 0.25 (the silhouette, a hit against the
    // background, is left out and saturates); RGBA's is 0.5 (the silhouette's color
    // against black: finite values). R differs by dr on rows 50-59.
    const double dr = double(0.5f + 0.01f) - 0.5;
    EXPECT_EQ(heatScales(c), (std::vector<double>{0.5, 0.25}));
    EXPECT_EQ(c.layerErrorMaps[1][size_t(5) * kW + 81], std::numeric_limits<float>::infinity());
    EXPECT_EQ(c.layerErrorMaps[1][size_t(5) * kW + 10], 0.25f);
    EXPECT_EQ(c.layerErrorMaps[0][size_t(55) * kW + 10], float(dr));
    // The Z map: the 0.25 rows at full brightness, equal pixels black, the silhouette
    // saturated. The combined map shows each pixel's largest error / its layer's
    // scale: dr / 0.5 where only R differs, 0.25 / 0.25 on the Z rows.
    const FloatImage z = layerHeatMap(c, 1, 0.25);
    EXPECT_GT(z.at(10, 5, 1), 0.95f);
    EXPECT_LT(z.at(10, 30, 0) + z.at(10, 30, 1) + z.at(10, 30, 2), 0.05f);
    EXPECT_GT(z.at(81, 30, 1), 0.95f);
    const FloatImage all = heatMap(c, heatScales(c));
    const FloatImage expected = layerHeatMap(c, 0, 0.5);
    for (int ch = 0; ch < 3; ++ch) {
        EXPECT_EQ(all.at(10, 55, ch), expected.at(10, 55, ch)) << ch;
        EXPECT_EQ(all.at(10, 5, ch), z.at(10, 5, ch)) << ch;
    }
    // One scale for every layer (--diff-scale) gives the old single-scale map.
    const FloatImage uniform = heatMap(c, 0.25);
    EXPECT_GT(uniform.at(10, 5, 1), 0.95f);
}

TEST(ImageIo, DiffImagesReadBack)
{
    const std::string dir = tempDir("diffimage");
    const Comparison c = compareImages(grey(), perturbed(), {});
    writeDiffImage(c, {0.125}, dir + "/d.exr");
    writeDiffImage(c, {0.125}, dir + "/d.png");
    const FloatImage exr = readImage(dir + "/d.exr");
    EXPECT_EQ(exr.channels, (std::vector<std::string>{"R", "G", "B", "error.Y"}));
    EXPECT_EQ(exr.at(3, 3, 3), 0.125f);
    EXPECT_EQ(exr.at(120, 3, 3), 0.0f);
    const FloatImage png = readImage(dir + "/d.png");
    EXPECT_EQ(png.width, kW);
    EXPECT_EQ(png.height, kH);
    EXPECT_EQ(png.channelCount(), 3);
    EXPECT_GT(png.at(3, 3, 0), 0.95f);
}

TEST(ImageIo, WriteReadRoundTripAndErrors)
{
    const std::string dir = tempDir("io");
    writeImage(perturbed(), dir + "/p.exr");
    const FloatImage back = readImage(dir + "/p.exr");
    EXPECT_EQ(back.channels, perturbed().channels);
    EXPECT_EQ(back.pixels, perturbed().pixels);
    try {
        readImage(dir + "/none.exr");
        FAIL();
    } catch (const IoError& e) {
        EXPECT_EQ(std::string(e.what()), "cannot read '" + dir + "/none.exr': no such file");
    }
    std::ofstream(dir + "/junk.exr") << "not an image";
    try {
        readImage(dir + "/junk.exr");
        FAIL();
    } catch (const IoError& e) {
        EXPECT_EQ(std::string(e.what()).rfind("cannot read '" + dir + "/junk.exr': ", 0), 0u) << e.what();
    }
}

TEST(ImageIo, DisplayTransformIsClampedSrgb)
{
    FloatImage a(2, 1, {"R", "G", "B", "A"}, 0.0f);
    a.at(0, 0, 0) = 0.5f;   // → 0.7354
    a.at(0, 0, 1) = 2.0f;   // clamped → 1
    a.at(0, 0, 2) = 0.002f; // linear segment → 12.92·0.002
    const FloatImage d = displayImage(a);
    EXPECT_NEAR(d.at(0, 0, 0), 1.055 * std::pow(0.5, 1 / 2.4) - 0.055, 1e-6);
    EXPECT_EQ(d.at(0, 0, 1), 1.0f);
    EXPECT_NEAR(d.at(0, 0, 2), 0.02584, 1e-6);
    // Without R, G and B: grey from the first channel (0.25 → 0.5371), not the second.
    FloatImage za(1, 1, {"Z", "A"}, 0.25f);
    za.at(0, 0, 1) = 0.9f;
    const FloatImage z = displayImage(za);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(z.at(0, 0, c), 1.055 * std::pow(0.25, 1 / 2.4) - 0.055, 1e-6) << c;
}

TEST(Report, Base64AndNumbers)
{
    auto b64 = [](const std::string& s) { return base64Encode(std::vector<unsigned char>(s.begin(), s.end())); };
    EXPECT_EQ(b64("Man"), "TWFu");
    EXPECT_EQ(b64("Ma"), "TWE=");
    EXPECT_EQ(b64("M"), "TQ==");
    EXPECT_EQ(b64(""), "");
    EXPECT_EQ(formatNumber(0.1), "0.1");
    EXPECT_EQ(formatNumber(25.0), "25");
    EXPECT_EQ(formatNumber(kInf), "inf");
    EXPECT_EQ(formatNumber(-kInf), "-inf");
    const std::vector<unsigned char> png = encodePng(displayImage(grey()));
    ASSERT_GT(png.size(), 8u);
    EXPECT_EQ(png[1], 'P');
    EXPECT_EQ(png[2], 'N');
    EXPECT_EQ(png[3], 'G');
}

TEST(Report, JsonHoldsTheNumbers)
{
    FrameResult r;
    r.pathA = "a.exr";
    r.pathB = "b.exr";
    r.comparison = compareImages(grey(), perturbed(), {});
    r.heatScales = {0.125};
    FrameResult missing;
    missing.frame = 3;
    missing.error = "b.0003.exr does not exist";
    Report report("a.exr", "b.exr", Thresholds{}, true);
    report.add(r, nullptr, nullptr);
    report.add(missing, nullptr, nullptr);
    const std::string json = report.json();
    EXPECT_NE(json.find("{\"name\": \"R\", \"channels\": [\"R\"], \"mean\": 0.03125, \"rms\": 0.0625, \"max\": 0.125, "
                        "\"max_x\": 0, \"max_y\": 0, \"max_channel\": \"R\", \"psnr\": 24.0823996531"),
              std::string::npos)
        << json;
    EXPECT_NE(json.find("\"fail_pixels\": 4800, \"fail_percent\": 25}"), std::string::npos);
    EXPECT_NE(json.find("\"psnr\": \"inf\""), std::string::npos);
    EXPECT_NE(json.find("\"status\": \"ERROR\", \"exit_code\": 3, \"error\": \"cannot compare: b.0003.exr does not exist\""),
              std::string::npos);
    EXPECT_NE(json.find("\"summary\": {\"frames\": 2, \"pass\": 0, \"warn\": 0, \"fail\": 1, \"error\": 1, \"exit_code\": 3}"),
              std::string::npos);
    const Summary s = summarize(report.results());
    EXPECT_EQ(s.exitCode, 3);
    // The page embeds the heat map of the compared pair.
    EXPECT_NE(report.html().find("data:image/png;base64,iVBORw0KGgo"), std::string::npos);
}

TEST(DisplayError, IsMeasuredInSrgbOverCoveredPixelsWithBlockPercentiles)
{
    // 80×80 pixels, ten by ten 8×8 blocks; the reference is linear 0.2 grey with
    // A = 1, except column 0..7 of row 0..7 (the first block) at A = 0: not covered.
    // The image is the reference with two blocks raised to the linear value whose
    // sRGB code is 10 more, and one covered pixel of a third block raised by 30 codes.
    const int n = 80;
    FloatImage reference(n, n, {"R", "G", "B", "A"}, 0.2f), image;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) reference.at(x, y, 3) = (x < 8 && y < 8) ? 0.0f : 1.0f;
    image = reference;
    const auto linearOf = [](double code) { // the sRGB decode of code/255
        const double v = code / 255.0;
        return float(v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4));
    };
    const double grey = 255.0 * double(srgbEncode(0.2f));
    const float up10 = linearOf(grey + 10), up30 = linearOf(grey + 30);
    for (int y = 8; y < 24; ++y) // blocks (0, 1) and (0, 2): rows 8..23, columns 0..7
        for (int x = 0; x < 8; ++x)
            for (int c = 0; c < 3; ++c) image.at(x, y, c) = up10;
    for (int c = 0; c < 3; ++c) image.at(40, 40, c) = up30;
    // Uncovered pixels do not count, whatever they hold.
    for (int c = 0; c < 3; ++c) image.at(0, 0, c) = 1.0f;

    const DisplayError e = displayError(reference, image);
    EXPECT_EQ(e.pixels, std::size_t(n * n - 64));
    EXPECT_EQ(e.blocks, 99u);
    // Σ d² over channels: 128 pixels · 3 · 10² + 1 · 3 · 30²; RMS over 3 · 6336 values.
    const double tolerance = 0.05; // the decode above and srgbEncode round to the same code within float error
    EXPECT_NEAR(e.rms, std::sqrt((128.0 * 300.0 + 2700.0) / (3.0 * 6336.0)), tolerance);
    // Blocks sorted: 96 at 0, the single-pixel block at 30/8 = 3.75, two at 10. The
    // 99th percentile by nearest rank is the ⌈0.99 · 99⌉ = 99th: the largest, 10.
    EXPECT_NEAR(e.p99Block, 10.0, tolerance);
    // Every block covered (100), one at 10 only: the ⌈0.99 · 100⌉ = 99th of the sorted
    // hundred is the second largest, the single-pixel block's 3.75.
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) reference.at(x, y, 3) = 1.0f;
    for (int y = 16; y < 24; ++y)
        for (int x = 0; x < 8; ++x)
            for (int c = 0; c < 3; ++c) image.at(x, y, c) = reference.at(x, y, c);
    for (int c = 0; c < 3; ++c) image.at(0, 0, c) = reference.at(0, 0, c);
    const DisplayError covered = displayError(reference, image);
    EXPECT_EQ(covered.blocks, 100u);
    EXPECT_NEAR(covered.p99Block, 3.75, tolerance);
    EXPECT_THROW(displayError(reference, FloatImage(n, n - 1, {"R", "G", "B"})), IncomparableError);
}

TEST(DisplayError, ABlockIsMeasuredOverAllItsPixelsAsTheEyeSeesIt)
{
    // One 8×8 block whose left half is covered (A = 1) and right half not: a silhouette.
    // The image is 20 sRGB codes off on one covered pixel and one uncovered one. The
    // RMS counts the covered pixel only; the block's RMS is over all 64 pixels (a lone
    // edge pixel is diluted by its block as on screen, not a block of its own).
    FloatImage reference(8, 8, {"R", "G", "B", "A"}, 0.0f);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 4; ++x) {
            for (int c = 0; c < 3; ++c) reference.at(x, y, c) = 0.2f;
            reference.at(x, y, 3) = 1.0f;
        }
    FloatImage image = reference;
    const double grey = 255.0 * double(srgbEncode(0.2f));
    const double v = (grey + 20.0) / 255.0;
    const float up20 = float(std::pow((v + 0.055) / 1.055, 2.4));
    const double black20 = 20.0 / 255.0;
    const float dark20 = float(std::pow((black20 + 0.055) / 1.055, 2.4)); // code 20 over black
    for (int c = 0; c < 3; ++c) {
        image.at(1, 1, c) = up20;
        image.at(6, 6, c) = dark20;
    }
    const DisplayError e = displayError(reference, image);
    const double tolerance = 0.05;
    EXPECT_EQ(e.pixels, 32u);
    EXPECT_EQ(e.blocks, 1u);
    EXPECT_NEAR(e.rms, std::sqrt(400.0 / 32.0), tolerance);
    EXPECT_NEAR(e.p99Block, std::sqrt(2.0 * 400.0 / 64.0), tolerance);
}
