// End-to-end test of `hamilton diff --report` on render-like frames: RGBA and a
// depth whose background is FLT_MAX (3.4e38, as Hamilton writes where no ray hit).
// Each layer's heat map is scaled by the largest difference of its finite,
// non-background values, which the test knows by construction and reads back from
// the full-size heat maps; the page has the A/B toggle and links to full-size
// pictures.

#include "image/image_io.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

using namespace hamilton::image;
namespace fs = std::filesystem;

namespace {

constexpr int kW = 96, kH = 64;

std::string slurp(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
}

/// A frame: a grey block, hit (RGB 0.5, A = 1, Z = 2) on x < `hitWidth`,
/// background (RGBA 0, Z = FLT_MAX) elsewhere; Z += `dz` on rows 0-7 and dz / 2 on
/// rows 8-15 of the hit region.
FloatImage frame(int hitWidth, float dz)
{
    FloatImage image(kW, kH, {"R", "G", "B", "A", "Z"}, 0.0f);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const bool hit = x < hitWidth;
            for (int c = 0; c < 3; ++c) image.at(x, y, c) = hit ? 0.5f : 0.0f;
            image.at(x, y, 3) = hit ? 1.0f : 0.0f;
            image.at(x, y, 4) = !hit ? std::numeric_limits<float>::max() : 2.0f + (y < 8 ? dz : y < 16 ? dz / 2 : 0.0f);
        }
    return image;
}

/// OIIO's inferno color of `v` (the reference the heat maps are checked against).
std::array<float, 3> inferno(float v)
{
    OIIO::ImageBuf one(OIIO::ImageSpec(1, 1, 1, OIIO::TypeDesc::FLOAT));
    one.setpixel(0, 0, &v);
    const OIIO::ImageBuf color = OIIO::ImageBufAlgo::color_map(one, 0, "inferno");
    std::array<float, 3> rgb{};
    color.getpixel(0, 0, rgb.data(), 3);
    return rgb;
}

void expectColor(const FloatImage& png, int x, int y, const std::array<float, 3>& rgb, const std::string& what)
{
    // An 8-bit PNG holds each value to within half a step of 1/255.
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(png.at(x, y, c), rgb[size_t(c)], 0.5 / 255 + 1e-6) << what << " channel " << c;
}

} // namespace

TEST(DiffReport, HeatMapsScaledOverFiniteNonBackgroundValues)
{
    const std::string dir = (fs::temp_directory_path() / ("hamilton_diff_report_" + std::to_string(::getpid()))).string();
    fs::remove_all(dir);
    fs::create_directories(dir);
    // Frame 1: B's silhouette is 6 pixels wider and its depth 0.25 farther on rows
    // 0-7 (0.125 on rows 8-15). Frame 2: the same silhouette, depth 0.5 / 0.25.
    writeImage(frame(40, 0.0f), dir + "/a.0001.exr");
    writeImage(frame(46, 0.25f), dir + "/b.0001.exr");
    writeImage(frame(40, 0.0f), dir + "/a.0002.exr");
    writeImage(frame(46, 0.5f), dir + "/b.0002.exr");
    const std::string cmd = "cd '" + dir + "' && '" HAMILTON_EXECUTABLE
                            "' diff a.####.exr b.####.exr --report rep >out.txt 2>err.txt";
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    ASSERT_EQ(WEXITSTATUS(status), 2) << slurp(dir + "/err.txt");

    // The JSON names each layer's scale: RGBA 1 (the silhouette's alpha, 1 against
    // 0: finite values), Z the largest depth difference where both images hit.
    const std::string json = slurp(dir + "/rep/report.json");
    EXPECT_NE(json.find("\"heat_scales\": {\"RGBA\": 1, \"Z\": 0.25}"), std::string::npos) << json;
    EXPECT_NE(json.find("\"heat_scales\": {\"RGBA\": 1, \"Z\": 0.5}"), std::string::npos) << json;

    // Read the full-size depth heat maps back: the largest difference at full
    // brightness, half of it at inferno(0.5), equal depths at inferno(0), the
    // silhouette (a hit against the background) saturated.
    for (int f = 0; f < 2; ++f) {
        const std::string path = dir + "/rep/images/f" + std::to_string(f) + ".diff.Z.png";
        ASSERT_TRUE(fs::exists(path)) << path;
        const FloatImage z = readImage(path);
        ASSERT_EQ(z.width, kW);
        ASSERT_EQ(z.height, kH);
        const std::string frameName = "frame " + std::to_string(f + 1);
        expectColor(z, 10, 3, inferno(1.0f), frameName + " largest depth difference");
        expectColor(z, 10, 12, inferno(0.5f), frameName + " half of it");
        expectColor(z, 10, 40, inferno(0.0f), frameName + " equal depths");
        expectColor(z, 42, 40, inferno(1.0f), frameName + " silhouette");
        expectColor(z, 80, 40, inferno(0.0f), frameName + " background in both");
        // The combined map: Z rows 8-15 at half of Z's scale, RGBA equal there.
        const FloatImage all = readImage(dir + "/rep/images/f" + std::to_string(f) + ".diff.png");
        expectColor(all, 10, 12, inferno(0.5f), frameName + " combined, half");
    }

    // The page: A/B toggles (click, space, A and B keys), full-size links that exist.
    const std::string html = slurp(dir + "/rep/index.html");
    EXPECT_NE(html.find("<figure class=\"ab\" data-frame=\"f0\" data-show=\"A\">"), std::string::npos);
    EXPECT_NE(html.find("<figure class=\"ab\" data-frame=\"f1\" data-show=\"A\">"), std::string::npos);
    EXPECT_NE(html.find("addEventListener('click'"), std::string::npos);
    EXPECT_NE(html.find("document.addEventListener('keydown'"), std::string::npos);
    for (const char* name : {"f0.A", "f0.B", "f0.diff", "f0.diff.RGBA", "f0.diff.Z", "f1.A", "f1.B", "f1.diff.Z"}) {
        const std::string link = std::string("images/") + name + ".png";
        EXPECT_NE(html.find("<a href=\"" + link + "\">"), std::string::npos) << link;
        ASSERT_TRUE(fs::exists(dir + "/rep/" + link)) << link;
        EXPECT_EQ(readImage(dir + "/rep/" + link).width, kW) << link;
    }
    EXPECT_NE(html.find("Z: black 0, bright 0.25"), std::string::npos);
    EXPECT_EQ(html.find("src=\"http"), std::string::npos);
    fs::remove_all(dir);
}
