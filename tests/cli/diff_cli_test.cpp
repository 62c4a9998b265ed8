// End-to-end tests of `hamilton diff`: exit codes 0/1/2/3 with their exact
// boundaries, the messages of incomparable inputs, sequences (patterns and
// directories), difference images, the JSON report, and the HTML report rendered
// by headless Chromium (skipped when Chromium is absent).

#include "image/image_io.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace hamilton::image;
namespace fs = std::filesystem;

namespace {

constexpr int kW = 160, kH = 120;

struct Outcome {
    int code = -1;
    std::string out, err;
};

std::string slurp(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
}

/// The folder with this test's inputs (made once per process).
class DiffCli : public ::testing::Test {
protected:
    static void SetUpTestSuite()
    {
        sDir = (fs::temp_directory_path() / ("hamilton_diff_cli_" + std::to_string(::getpid()))).string();
        fs::remove_all(sDir);
        fs::create_directories(sDir + "/seqA");
        fs::create_directories(sDir + "/seqB");
        fs::create_directories(sDir + "/dirB");
        // a.exr: a teal color (0, 0.5, 0.5), A = 1; b.exr: R += 0.125 on x < 40 (25 %).
        FloatImage a(kW, kH, {"R", "G", "B", "A"}, 0.5f);
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x) {
                a.at(x, y, 0) = 0.0f;
                a.at(x, y, 3) = 1.0f;
            }
        FloatImage b = a;
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW / 4; ++x) b.at(x, y, 0) = 0.125f;
        writeImage(a, sDir + "/a.exr");
        writeImage(b, sDir + "/b.exr");
        writeImage(FloatImage(320, 240, a.channels, 0.5f), sDir + "/big.exr");
        writeImage(FloatImage(kW, kH, {"R", "G", "B"}, 0.5f), sDir + "/rgb.exr");
        std::ofstream(sDir + "/junk.exr") << "this is not an EXR file";
        // Sequences: frames 1-3 in A; B has frame 2 perturbed and lacks frame 3.
        for (int f = 1; f <= 3; ++f) writeImage(a, sDir + "/seqA/img." + std::to_string(10000 + f).substr(1) + ".exr");
        writeImage(a, sDir + "/seqB/img.0001.exr");
        writeImage(b, sDir + "/seqB/img.0002.exr");
        // dirB: the same frames under other names, all three present.
        writeImage(a, sDir + "/dirB/other_1.exr");
        writeImage(b, sDir + "/dirB/other_2.exr");
        writeImage(a, sDir + "/dirB/other_3.exr");
    }
    static void TearDownTestSuite() { fs::remove_all(sDir); }

    /// Runs `hamilton diff ARGS` in the input folder.
    static Outcome diff(const std::string& args)
    {
        const std::string cmd = "cd '" + sDir + "' && '" HAMILTON_EXECUTABLE "' diff " + args + " >'" + sDir +
                                "/stdout' 2>'" + sDir + "/stderr'";
        const int status = std::system(cmd.c_str());
        Outcome r;
        r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        r.out = slurp(sDir + "/stdout");
        r.err = slurp(sDir + "/stderr");
        return r;
    }

    static std::string sDir;
};

std::string DiffCli::sDir;

} // namespace

TEST_F(DiffCli, IdenticalImagesPass)
{
    const Outcome r = diff("a.exr a.exr");
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("PASS: max error 0, 0 pixels over --warn 1e-06, 0 over --fail 1e-06\n"), std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("SSIM (luminance, 11x11 Gaussian): 1\n"), std::string::npos) << r.out;
    EXPECT_EQ(r.err, "");
}

TEST_F(DiffCli, SsimWithoutColorSaysSoNeverNan)
{
    // Issue 27: comparing Z (or N) alone printed "ssim nan"; SSIM is of R, G, B's
    // luminance, so without them there is none, and the reader is told why.
    const Outcome r = diff("a.exr a.exr --channels A"); // alpha alone: no R, G, B
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("SSIM (luminance, 11x11 Gaussian): n/a (no R, G, B compared)\n"), std::string::npos)
        << r.out;
    EXPECT_EQ(r.out.find(" nan"), std::string::npos) << r.out; // (not the "nan" of "luminance")
}

TEST_F(DiffCli, KnownPerturbationFailsWithKnownNumbers)
{
    const Outcome r = diff("a.exr b.exr --json -");
    EXPECT_EQ(r.code, 2) << r.err;
    // R: 25 % of values off by 0.125 → mean 0.03125, RMS 0.0625, PSNR 10 log10(256).
    EXPECT_NE(r.out.find("{\"name\": \"R\", \"channels\": [\"R\"], \"mean\": 0.03125, \"rms\": 0.0625, \"max\": 0.125, "
                         "\"max_x\": 0, \"max_y\": 0, \"max_channel\": \"R\", \"psnr\": 24.0823996531"),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("\"warn_pixels\": 4800, \"warn_percent\": 25, \"fail_pixels\": 4800, \"fail_percent\": 25}"),
              std::string::npos);
    EXPECT_NE(r.out.find("\"reason\": \"4800 pixels (25%) over --fail 1e-06, more than --failpercent 0\""),
              std::string::npos);
}

TEST_F(DiffCli, TableOnStdout)
{
    const Outcome r = diff("a.exr b.exr");
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("A: a.exr\nB: b.exr\n160x120, 19200 pixels, 4 channels compared\n"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("\nFAIL: 4800 pixels (25%) over --fail 1e-06, more than --failpercent 0\n"), std::string::npos);
    EXPECT_EQ(r.err, "");
}

TEST_F(DiffCli, FailBoundaryAndWarnCode)
{
    // error == --fail does not fail; the default --warn 1e-06 still applies: WARN (1).
    EXPECT_EQ(diff("a.exr b.exr --fail 0.125").code, 1);
    EXPECT_EQ(diff("a.exr b.exr --fail 0.125 --warn 0.125").code, 0);
    EXPECT_EQ(diff("a.exr b.exr --fail 0.12499999 --warn 0.125").code, 2);
}

TEST_F(DiffCli, PercentBoundaries)
{
    // 25 % of pixels fail: --failpercent 25 allows it, 24.99 does not.
    EXPECT_EQ(diff("a.exr b.exr --fail 0.1 --failpercent 25 --warn 0.1 --warnpercent 25").code, 0);
    EXPECT_EQ(diff("a.exr b.exr --fail 0.1 --failpercent 24.99 --warn 0.1 --warnpercent 25").code, 2);
    const Outcome warn = diff("a.exr b.exr --fail 0.1 --failpercent 25 --warn 0.1 --warnpercent 24.99");
    EXPECT_EQ(warn.code, 1);
    EXPECT_NE(warn.out.find("WARN: 4800 pixels (25%) over --warn 0.1, more than --warnpercent 24.99\n"),
              std::string::npos)
        << warn.out;
    EXPECT_EQ(diff("a.exr b.exr --fail 1 --warn 1 --hardfail 0.1").code, 2);
    EXPECT_EQ(diff("a.exr b.exr --fail 1 --warn 1 --hardwarn 0.1").code, 1);
    EXPECT_EQ(diff("a.exr b.exr --fail 1 --warn 1 --hardfail 0.125 --hardwarn 0.125").code, 0);
}

TEST_F(DiffCli, ChannelSelection)
{
    EXPECT_EQ(diff("a.exr b.exr --channels G,B,A").code, 0);
    EXPECT_EQ(diff("a.exr b.exr --channels RGBA").code, 2);
    const Outcome r = diff("a.exr b.exr --channels R,N");
    EXPECT_EQ(r.code, 3);
    EXPECT_EQ(r.err, "hamilton: cannot compare: channel N is not in a.exr\n");
}

TEST_F(DiffCli, SizeMismatch)
{
    const Outcome r = diff("a.exr big.exr");
    EXPECT_EQ(r.code, 3);
    EXPECT_EQ(r.err, "hamilton: cannot compare: a.exr is 160x120, big.exr is 320x240\n");
    EXPECT_EQ(r.out, "");
}

TEST_F(DiffCli, ChannelMismatch)
{
    const Outcome r = diff("a.exr rgb.exr");
    EXPECT_EQ(r.code, 3);
    EXPECT_EQ(r.err, "hamilton: cannot compare: channels differ: only in a.exr: A\n");
}

TEST_F(DiffCli, MissingAndUnreadableFiles)
{
    Outcome r = diff("a.exr nothere.exr");
    EXPECT_EQ(r.code, 3);
    EXPECT_EQ(r.err, "hamilton: cannot compare: cannot read 'nothere.exr': no such file\n");
    r = diff("junk.exr a.exr");
    EXPECT_EQ(r.code, 3);
    EXPECT_EQ(r.err.rfind("hamilton: cannot compare: cannot read 'junk.exr': ", 0), 0u) << r.err;
}

TEST_F(DiffCli, BadArgumentsCannotCompare)
{
    Outcome r = diff("a.exr b.exr --fail -1");
    EXPECT_EQ(r.code, 3);
    EXPECT_EQ(r.err, "hamilton: diff: --fail must be >= 0, got -1\n");
    r = diff("a.exr");
    EXPECT_EQ(r.code, 3);
    EXPECT_NE(r.err.find("B is required"), std::string::npos) << r.err;
    r = diff("a.exr seqA/img.####.exr");
    EXPECT_EQ(r.code, 3);
    EXPECT_EQ(r.err, "hamilton: cannot compare: a.exr is one image, seqA/img.####.exr is a sequence\n");
}

TEST_F(DiffCli, SequenceWithMissingFrame)
{
    const Outcome r = diff("seqA/img.####.exr seqB/img.%04d.exr --fail 0.2 --warn 0.2");
    EXPECT_EQ(r.code, 3);
    EXPECT_EQ(r.err, "hamilton: cannot compare: frame 3: seqB/img.0003.exr does not exist\n");
    std::istringstream lines(r.out);
    std::string line;
    std::vector<std::string> all;
    while (std::getline(lines, line)) all.push_back(line);
    ASSERT_EQ(all.size(), 4u) << r.out;
    EXPECT_EQ(all[0].rfind("frame      1  PASS   max 0 ", 0), 0u) << all[0];
    EXPECT_EQ(all[1].rfind("frame      2  PASS   max 0.125 ", 0), 0u) << all[1];
    EXPECT_EQ(all[2], "frame      3  ERROR  cannot compare: seqB/img.0003.exr does not exist");
    EXPECT_EQ(all[3], "summary: 3 frames: 2 pass, 0 warn, 0 fail, 1 cannot compare; largest error 0.125 in frame 2; "
                      "ERROR");
}

TEST_F(DiffCli, DirectoriesMatchByFrameNumber)
{
    Outcome r = diff("seqA dirB --diff-image out/heat.####.png");
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.out.find("summary: 3 frames: 2 pass, 0 warn, 1 fail, 0 cannot compare; largest error 0.125 in frame "
                         "2; FAIL\n"),
              std::string::npos)
        << r.out;
    EXPECT_TRUE(fs::exists(sDir + "/out/heat.0001.png"));
    EXPECT_TRUE(fs::exists(sDir + "/out/heat.0002.png"));
    r = diff("seqA seqB");
    EXPECT_EQ(r.code, 3);
    EXPECT_EQ(r.err, "hamilton: cannot compare: frame 3: no file for frame 3 in seqB\n");
    r = diff("seqA dirB --diff-image heat.png");
    EXPECT_EQ(r.code, 3);
    EXPECT_EQ(r.err, "hamilton: diff: --diff-image heat.png needs a frame pattern (# or %04d) for sequences\n");
}

TEST_F(DiffCli, DiffImagesInBothFormats)
{
    const Outcome r = diff("a.exr b.exr --diff-image d/heat.exr --diff-image d/heat.png");
    EXPECT_EQ(r.code, 2);
    const FloatImage exr = readImage(sDir + "/d/heat.exr");
    ASSERT_EQ(exr.channelIndex("error.Y"), 3);
    EXPECT_EQ(exr.at(0, 0, 3), 0.125f);
    EXPECT_EQ(exr.at(100, 0, 3), 0.0f);
    const FloatImage png = readImage(sDir + "/d/heat.png");
    EXPECT_EQ(png.width, kW);
    EXPECT_EQ(png.channelCount(), 3);
    EXPECT_GT(png.at(0, 0, 1), png.at(100, 0, 1) + 0.5f);  // bright where it differs
}

TEST_F(DiffCli, PngInputsAndJsonFile)
{
    // Any format OIIO reads: the heat maps written above are PNGs; 8-bit values
    // differ by multiples of 1/255.
    ASSERT_EQ(diff("a.exr b.exr --diff-image p/one.png").code, 2);
    ASSERT_EQ(diff("a.exr a.exr --diff-image p/zero.png").code, 0);
    Outcome r = diff("p/one.png p/one.png");
    EXPECT_EQ(r.code, 0) << r.err;
    r = diff("p/zero.png p/one.png --json p/out.json");
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("3 channels compared"), std::string::npos) << r.out;  // the table still goes to stdout
    const std::string json = slurp(sDir + "/p/out.json");
    EXPECT_NE(json.find("\"fail_pixels\": 4800, \"fail_percent\": 25}"), std::string::npos) << json;
}

TEST_F(DiffCli, HtmlReportRendersInChromium)
{
    const Outcome r = diff("a.exr b.exr --report rep");
    ASSERT_EQ(r.code, 2);
    const std::string html = slurp(sDir + "/rep/index.html");
    const std::string json = slurp(sDir + "/rep/report.json");
    EXPECT_NE(json.find("\"fail_pixels\": 4800"), std::string::npos);
    size_t images = 0;
    for (size_t at = html.find("src=\"data:image/png;base64,"); at != std::string::npos;
         at = html.find("src=\"data:image/png;base64,", at + 1))
        ++images;
    EXPECT_EQ(images, 3u);  // A, B, heat map
    EXPECT_EQ(html.find("src=\"http"), std::string::npos);  // self-contained

    const char* chromium = "/usr/bin/chromium";
    if (!fs::exists(chromium)) GTEST_SKIP() << "chromium is not installed";
    const std::string shot = sDir + "/shot.png";
    const std::string cmd = std::string("timeout 120 ") + chromium +
                            " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
                            " --disable-background-networking --disable-component-update --disable-sync"
                            " --user-data-dir='" + sDir + "/chromium-profile' --screenshot='" + shot +
                            "' --window-size=1200,900 'file://" + sDir + "/rep/index.html' >/dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const FloatImage s = readImage(shot);
    ASSERT_EQ(s.width, 1200);
    ASSERT_GE(s.channelCount(), 3);
    // The page is not blank: the pixel values vary, and image A's teal
    // (sRGB 0, 188, 188) covers a large area (the images are shown ~380 px wide).
    double sum = 0, sumSquares = 0;
    size_t teal = 0;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            const float r8 = s.at(x, y, 0) * 255, g8 = s.at(x, y, 1) * 255, b8 = s.at(x, y, 2) * 255;
            sum += g8;
            sumSquares += double(g8) * g8;
            if (r8 < 6 && std::abs(g8 - 188) < 6 && std::abs(b8 - 188) < 6) ++teal;
        }
    const double n = double(s.width) * s.height;
    const double stddev = std::sqrt(std::max(0.0, sumSquares / n - (sum / n) * (sum / n)));
    EXPECT_GT(stddev, 20.0);
    EXPECT_GT(teal, 50000u) << "teal pixels in the screenshot";
}
