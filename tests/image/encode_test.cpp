// Tests of frame encodings (image/encode.h) and frame files (image/frame_file.h):
// PNG, TIFF, JPEG and HDR of a synthetic beauty against what oiiotool makes of the
// same beauty written as EXR (an independent implementation: OCIO's sRGB, OIIO's
// unpremult), the filmic curve's values, downscaled previews, the refusals and the
// identity that --resume reads back.

#include "image/encode.h"
#include "image/frame_file.h"
#include "image/image_io.h"
#include "util/error.h"
#include "util/process.h"

#include <gtest/gtest.h>

#include <Imath/half.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

using namespace hamilton;
using namespace hamilton::image;

namespace {

namespace fs = std::filesystem;

constexpr int kW = 64, kH = 48;

bool hasProgram(const std::string& name)
{
    try {
        return runProgram({name, "--help"}).status >= 0;
    } catch (const IoError&) {
        return false;
    }
}

/// A beauty as the renderer makes it: straight colors S (some above 1) with
/// coverage A in [0, 1], stored as C = A·S + (1 − A)·background, rounded to half
/// (what the EXR holds), so that the EXR and the direct encoding see the same values.
struct Planes {
    std::vector<float> p[4];
    explicit Planes(std::array<float, 3> bg = {0, 0, 0})
    {
        for (auto& v : p) v.resize(std::size_t(kW) * kH);
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x) {
                const std::size_t i = std::size_t(y) * kW + std::size_t(x);
                const float a = x < 8 ? 0.0f : x >= 56 ? 1.0f : float(y) / float(kH - 1);
                const float s[3] = {1.4f * float(x) / kW, 0.05f + 0.9f * float(y) / kH, 0.5f * float((x * 7 + y * 3) % 11) / 10};
                for (int c = 0; c < 3; ++c) p[c][i] = float(Imath::half(a * s[c] + (1 - a) * bg[std::size_t(c)]));
                p[3][i] = float(Imath::half(a));
            }
    }
    Beauty beauty() const { return Beauty{kW, kH, {p[0].data(), p[1].data(), p[2].data(), p[3].data()}}; }
};

std::string tempDir(const std::string& name)
{
    const fs::path dir = fs::path(HAMILTON_BINARY_DIR) / "tests" / "image_encode" / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir.string();
}

/// The beauty as a 4-channel half EXR, the way render writes R,G,B,A.
void writeExrBeauty(const Planes& planes, const std::string& path)
{
    std::vector<unsigned char> bytes(std::size_t(kW) * kH * 4 * sizeof(Imath::half));
    for (std::size_t i = 0; i < std::size_t(kW) * kH; ++i)
        for (int c = 0; c < 4; ++c) {
            const Imath::half h(planes.p[c][i]);
            std::memcpy(&bytes[(i * 4 + std::size_t(c)) * sizeof h], &h, sizeof h);
        }
    LayeredImage layers;
    layers.width = kW;
    layers.height = kH;
    layers.channels = {{"R", true}, {"G", true}, {"B", true}, {"A", true}};
    layers.alphaChannel = 3;
    layers.pixels = bytes.data();
    writeLayers(path, layers);
}

void oiiotool(const std::vector<std::string>& args)
{
    std::vector<std::string> all = {"oiiotool"};
    all.insert(all.end(), args.begin(), args.end());
    const ProgramResult r = runProgram(all);
    ASSERT_EQ(r.status, 0) << r.err;
}

/// The largest difference between two images' channels, over the channels of `a`.
double maxDifference(const FloatImage& a, const FloatImage& b)
{
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    EXPECT_EQ(a.channels, b.channels);
    if (a.pixels.size() != b.pixels.size()) return 1e9;
    double worst = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) worst = std::max(worst, double(std::abs(a.pixels[i] - b.pixels[i])));
    return worst;
}

class EncodeTest : public ::testing::Test {
protected:
    void SetUp() override
    {
        if (!hasProgram("oiiotool")) GTEST_SKIP() << "oiiotool (openimageio-tools) is not installed";
    }
};

} // namespace

TEST(Filmic, NarkowiczCurveValues)
{
    // f(x) = x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14), worked out by hand.
    EXPECT_EQ(filmicTone(0.0f), 0.0f);
    EXPECT_EQ(filmicTone(-1.0f), 0.0f);
    EXPECT_NEAR(filmicTone(0.18f), 0.086724 / 0.324932, 1e-6);
    EXPECT_NEAR(filmicTone(1.0f), 2.54 / 3.16, 1e-6);
    EXPECT_NEAR(filmicTone(1e30f), 2.51 / 2.43, 1e-6);
    float previous = 0;
    for (int i = 1; i <= 1000; ++i) {  // increasing on [0, 100]
        const float v = filmicTone(0.1f * float(i));
        EXPECT_GT(v, previous) << i;
        previous = v;
    }
    // The display value clamps the curve's overshoot (f > 1 above x ≈ 4.3) to 1.
    EXPECT_EQ(displayValue(100.0f, View::Filmic), 1.0f);
    EXPECT_NEAR(displayValue(1.0f, View::Filmic), srgbEncode(float(2.54 / 3.16)), 1e-6);
    EXPECT_EQ(displayValue(1.0f, View::Standard), 1.0f);
}

TEST_F(EncodeTest, PngMatchesOiiotoolUnpremultSrgbWithin1Of255)
{
    const std::string dir = tempDir("png");
    const Planes planes;
    writeExrBeauty(planes, dir + "/beauty.exr");
    writeBeauty(dir + "/ours.png", planes.beauty(), {});
    oiiotool({dir + "/beauty.exr", "--ch", "R,G,B,A", "--unpremult", "--colorconvert", "linear", "sRGB", "-d",
              "uint8", "-o", dir + "/ref.png"});
    const FloatImage ours = readImage(dir + "/ours.png"), ref = readImage(dir + "/ref.png");
    EXPECT_EQ(ours.channels, (std::vector<std::string>{"R", "G", "B", "A"}));
    // Both are 8-bit: a difference of one code value at most (rounding of two
    // float implementations of the same sRGB curve).
    EXPECT_LE(maxDifference(ours, ref), 1.0 / 255 + 1e-6);
}

TEST_F(EncodeTest, Tiff16MatchesOiiotoolWithin1Of255)
{
    const std::string dir = tempDir("tif");
    const Planes planes;
    writeExrBeauty(planes, dir + "/beauty.exr");
    writeBeauty(dir + "/ours.tif", planes.beauty(), {});
    EXPECT_EQ(frameFormat(dir + "/ours.tif", kW, kH).bits, 16);
    oiiotool({dir + "/beauty.exr", "--ch", "R,G,B,A", "--unpremult", "--colorconvert", "linear", "sRGB", "-d",
              "uint16", "-o", dir + "/ref.tif"});
    const FloatImage ours = readImage(dir + "/ours.tif"), ref = readImage(dir + "/ref.tif");
    // 16 bits: the two sRGB implementations agree far closer than 1/255.
    EXPECT_LE(maxDifference(ours, ref), 1.0 / 255);
}

TEST_F(EncodeTest, JpegIsTheCompositeOverTheBackground)
{
    // A non-black background: the JPEG (no alpha) is C itself, the composite.
    const std::string dir = tempDir("jpg");
    const Planes planes({0.2f, 0.3f, 0.4f});
    writeExrBeauty(planes, dir + "/beauty.exr");
    BeautySettings settings;
    settings.background = {0.2f, 0.3f, 0.4f};
    writeBeauty(dir + "/ours.jpg", planes.beauty(), settings);
    // JPEG is lossy, so the reference is oiiotool's JPEG of the composite, with the
    // same libjpeg settings (quality 95, full-resolution chroma).
    oiiotool({dir + "/beauty.exr", "--ch", "R,G,B", "--colorconvert", "linear", "sRGB", "-d", "uint8", "--attrib",
              "Compression", "jpeg:95", "--attrib", "jpeg:subsampling", "4:4:4", "-o", dir + "/ref.jpg"});
    const FloatImage ours = readImage(dir + "/ours.jpg"), ref = readImage(dir + "/ref.jpg");
    ASSERT_EQ(ours.channels, (std::vector<std::string>{"R", "G", "B"}));
    // The 8-bit inputs agree within one code (as for PNG); the DCT and its
    // quantisation can turn a one-code input difference into two codes at a few
    // pixels (here 1 % of them), so: at most 2/255 anywhere, 0.1/255 on average.
    EXPECT_LE(maxDifference(ours, ref), 2.0 / 255 + 1e-6);
    double sum = 0;
    for (std::size_t i = 0; i < ours.pixels.size(); ++i) sum += std::abs(ours.pixels[i] - ref.pixels[i]);
    EXPECT_LT(sum / double(ours.pixels.size()), 0.1 / 255);
}

TEST_F(EncodeTest, PngStraightAlphaOverAColoredBackground)
{
    // With a background the straight color is (C − (1 − A)·bg) / A: the colors
    // before the composite, which oiiotool gets from a black-background beauty.
    const std::string dir = tempDir("png_bg");
    const Planes black, colored({0.2f, 0.3f, 0.4f});
    writeExrBeauty(black, dir + "/black.exr");
    BeautySettings settings;
    settings.background = {0.2f, 0.3f, 0.4f};
    writeBeauty(dir + "/ours.png", colored.beauty(), settings);
    oiiotool({dir + "/black.exr", "--ch", "R,G,B,A", "--unpremult", "--colorconvert", "linear", "sRGB", "-d",
              "uint8", "-o", dir + "/ref.png"});
    FloatImage ours = readImage(dir + "/ours.png"), ref = readImage(dir + "/ref.png");
    // Where A = 0 the color is meaningless (ours: the background; oiiotool: 0).
    // Elsewhere half rounding of C and A (2^-11 relative) is amplified by 1/A:
    // compare where A ≥ 0.25 (rows y ≥ 12 of the ramp, and the opaque columns).
    double worst = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            if (ref.at(x, y, 3) < 0.25f) continue;
            for (int c = 0; c < 4; ++c) worst = std::max(worst, double(std::abs(ours.at(x, y, c) - ref.at(x, y, c))));
        }
    EXPECT_LE(worst, 1.0 / 255 + 1e-6);
}

TEST_F(EncodeTest, HdrIsTheLinearComposite)
{
    const std::string dir = tempDir("hdr");
    const Planes planes;
    writeBeauty(dir + "/ours.hdr", planes.beauty(), {});
    const FloatImage ours = readImage(dir + "/ours.hdr");
    ASSERT_EQ(ours.channelCount(), 3);
    // RGBE keeps an 8-bit mantissa per pixel, shared by the channels, truncated:
    // one step is 2^(e−8) with 2^(e−1) ≤ max channel < 2^e, at most 2/256 of it.
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const std::size_t i = std::size_t(y) * kW + std::size_t(x);
            const float top = std::max({planes.p[0][i], planes.p[1][i], planes.p[2][i]});
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(ours.at(x, y, c), planes.p[c][i], top / 128 + 1e-7) << x << "," << y;
        }
}

TEST_F(EncodeTest, DownscaledPreviewMatchesOiiotoolResize)
{
    const std::string dir = tempDir("preview");
    const Planes planes;
    writeExrBeauty(planes, dir + "/beauty.exr");
    BeautySettings settings;
    settings.width = 32;
    writeBeauty(dir + "/ours.png", planes.beauty(), settings);
    oiiotool({dir + "/beauty.exr", "--ch", "R,G,B,A", "--resize:filter=lanczos3", "32x24", "--unpremult",
              "--colorconvert", "linear", "sRGB", "-d", "uint8", "-o", dir + "/ref.png"});
    const FloatImage ours = readImage(dir + "/ours.png"), ref = readImage(dir + "/ref.png");
    EXPECT_EQ(ours.width, 32);
    EXPECT_EQ(ours.height, 24);  // 48 · 32 / 64
    // Half rounding of the EXR's C and A is amplified by 1/A: compare where the
    // filtered alpha is at least 0.25 (as for the colored background).
    double worst = 0;
    for (int y = 0; y < 24; ++y)
        for (int x = 0; x < 32; ++x) {
            const float a = ref.at(x, y, 3);
            if (a < 0.25f) continue;
            for (int c = 0; c < 4; ++c) worst = std::max(worst, double(std::abs(ours.at(x, y, c) - ref.at(x, y, c))));
        }
    EXPECT_LE(worst, 1.0 / 255 + 1e-6);
}

TEST(FrameFormat, ByExtension)
{
    EXPECT_EQ(frameFormat("a.exr", 8, 8).encoding, Encoding::Layers);
    EXPECT_EQ(frameFormat("a.EXR", 8, 8).encoding, Encoding::Layers);
    const FrameFormat png = frameFormat("a.png", 8, 8);
    EXPECT_EQ(png.encoding, Encoding::Display);
    EXPECT_EQ(png.bits, 8);
    EXPECT_TRUE(png.alpha);
    const FrameFormat jpg = frameFormat("a.jpeg", 8, 8);
    EXPECT_EQ(jpg.format, "jpeg");
    EXPECT_FALSE(jpg.alpha);
    EXPECT_EQ(frameFormat("a.tiff", 8, 8).bits, 16);
    EXPECT_EQ(frameFormat("a.hdr", 8, 8).encoding, Encoding::Linear);
}

TEST(FrameFormat, RefusalsSayWhy)
{
    const std::string works = "; write one of .exr (every layer), .png, .jpg, .tif, .hdr, .tga, .webp, .bmp";
    const auto message = [](const std::string& path, int w = 8, int h = 8) {
        try {
            (void)frameFormat(path, w, h);
        } catch (const IoError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_EQ(message("out/f.0001"), "cannot write 'out/f.0001': no extension to choose the format by" + works);
    EXPECT_EQ(message("f.txt"), "cannot write 'f.txt': OpenImageIO has no writer for '.txt'" + works);
    EXPECT_EQ(message("f.zfile"), "cannot write 'f.zfile': the zfile format cannot hold a color picture" + works);
    EXPECT_EQ(message("f.gif"),
              "cannot write 'f.gif': the gif format stores a reduced palette or small icons only" + works);
    EXPECT_EQ(message("f.jpg", 70000, 10),
              "cannot write 'f.jpg': 70000x10 is larger than jpeg stores (65535 pixels a side); write .png, .tif or .exr");
}

TEST_F(EncodeTest, StampReadsBackFromEveryFormat)
{
    const std::string dir = tempDir("stamp");
    const Planes planes;
    BeautySettings settings;
    settings.attributes = {{"hamilton:frame", "7"},
                           {"hamilton:scene_hash", "0123456789abcdef"},
                           {"hamilton:render_mode", "volume"},
                           {"hamilton:scene", "/a path/with spaces.toml"}};
    for (const char* ext : {"png", "jpg", "tif"}) {
        const std::string path = dir + "/f." + ext;
        writeBeauty(path, planes.beauty(), settings);
        const FrameStamp s = readFrameStamp(path);
        EXPECT_TRUE(s.readable) << ext;
        EXPECT_EQ(s.width, kW);
        EXPECT_EQ(s.frame, 7) << ext;
        EXPECT_EQ(s.sceneHash, "0123456789abcdef") << ext;
        EXPECT_EQ(s.renderMode, "volume") << ext;
        // Cut short: the header may read, the pixels do not.
        const auto size = fs::file_size(path);
        fs::resize_file(path, size / 2);
        EXPECT_FALSE(readFrameStamp(path).readable) << ext;
    }
    EXPECT_FALSE(readFrameStamp(dir + "/missing.png").readable);
    // OIIO's HDR reader returns no description: readable, but no identity (such a
    // frame is re-rendered on --resume, docs/DESIGN.md §3.11).
    writeBeauty(dir + "/f.hdr", planes.beauty(), settings);
    const FrameStamp hdr = readFrameStamp(dir + "/f.hdr");
    EXPECT_TRUE(hdr.readable);
    EXPECT_FALSE(hdr.frame.has_value());
}
