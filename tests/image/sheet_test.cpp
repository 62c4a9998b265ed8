// Tests of the contact sheet (image/sheet.h) and the movie (image/movie.h): the
// sheet read back (its size from the layout's formula, each tile's color, label
// pixels in every used strip and none in the unused cell), the movie read back by
// ffprobe (codec, frame count, frame rate, size), and the refusals.

#include "image/encode.h"
#include "image/image_io.h"
#include "image/movie.h"
#include "image/sequence.h"
#include "image/sheet.h"
#include "util/error.h"
#include "util/memory.h"
#include "util/process.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

using namespace hamilton;
using namespace hamilton::image;

namespace {

namespace fs = std::filesystem;

std::string tempDir(const std::string& name)
{
    const fs::path dir = fs::path(HAMILTON_BINARY_DIR) / "tests" / "image_sheet" / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir.string();
}

/// Five 64x48 opaque PNG frames 3..7, frame f of the solid linear grey 0.1·(f − 2).
std::string writeFrames(const std::string& dir)
{
    for (int f = 3; f <= 7; ++f) {
        std::vector<float> v(64 * 48, 0.1f * float(f - 2)), a(64 * 48, 1.0f);
        writeBeauty(dir + "/f." + std::to_string(f) + ".png", Beauty{64, 48, {v.data(), v.data(), v.data(), a.data()}},
                    {});
    }
    return dir + "/f.#.png";
}

bool hasProgram(const std::string& name)
{
    try {
        return runProgram({name, "-version"}).status == 0;
    } catch (const IoError&) {
        return false;
    }
}

} // namespace

TEST(SheetLayout, Formula)
{
    const SheetLayout l = sheetLayout(5, 64, 48, 3, 40);
    EXPECT_EQ(l.columns, 3);
    EXPECT_EQ(l.rows, 2);
    EXPECT_EQ(l.tileHeight, 30);  // 40 · 48 / 64
    EXPECT_EQ(l.width, 8 + 3 * (40 + 8));
    EXPECT_EQ(l.height, 8 + 2 * (30 + 22 + 8));
    EXPECT_EQ(l.tileX(4), 8 + 1 * 48);
    EXPECT_EQ(l.tileY(4), 8 + 1 * 60);
    EXPECT_EQ(sheetLayout(120, 16, 9, 0, 64).columns, 11);  // ⌈√120⌉
    EXPECT_EQ(sheetLayout(9, 16, 9, 0, 64).columns, 3);
    EXPECT_EQ(sheetLayout(2, 16, 9, 5, 64).columns, 2);     // never more columns than frames
    EXPECT_THROW(sheetLayout(0, 16, 9, 0, 64), ValueError);
    EXPECT_THROW(sheetLayout(3, 16, 9, 0, 8), ValueError);
}

TEST(ContactSheet, ReadBackTilesAndLabels)
{
    const std::string dir = tempDir("sheet");
    const std::string pattern = writeFrames(dir);
    const auto frames = listFrames(pattern, kindOf(pattern));
    ASSERT_EQ(frames.size(), 5u);
    const SheetLayout l = writeContactSheet(frames, dir + "/sheet.png", 3, 40);
    const FloatImage sheet = readImage(dir + "/sheet.png");
    ASSERT_EQ(sheet.width, 152);
    ASSERT_EQ(sheet.height, 128);
    const float grey = std::round(kSheetGrey * 255) / 255;
    int k = 0;
    for (const auto& [frame, file] : frames) {
        // The tile: the frame's solid color, sRGB-encoded (8 bits each way).
        const float want = srgbEncode(0.1f * float(frame - 2));
        EXPECT_NEAR(sheet.at(l.tileX(k) + 20, l.tileY(k) + 15, 0), want, 1.0 / 255 + 1e-6) << frame;
        // The label strip: some white text pixels, the rest the sheet's grey.
        int bright = 0, other = 0;
        for (int y = l.labelY(k); y < l.labelY(k) + kSheetLabelHeight; ++y)
            for (int x = l.tileX(k); x < l.tileX(k) + l.tileWidth; ++x) {
                const float v = sheet.at(x, y, 1);
                if (v > 0.8f) ++bright;
                else if (std::abs(v - grey) > 1e-6f) ++other;
            }
        EXPECT_GE(bright, 8) << "label of frame " << frame;
        EXPECT_LT(bright + other, 40 * 10) << "label of frame " << frame << " covers more than half its strip";
        ++k;
    }
    // The sixth cell is empty: all grey.
    for (int y = l.tileY(5); y < l.labelY(5) + kSheetLabelHeight; ++y)
        for (int x = l.tileX(5); x < l.tileX(5) + l.tileWidth; ++x) ASSERT_NEAR(sheet.at(x, y, 0), grey, 1e-6);
}

TEST(Movie, FfprobeReadsBackH264)
{
    if (!hasProgram("ffmpeg") || !hasProgram("ffprobe")) GTEST_SKIP() << "ffmpeg is not installed";
    const std::string dir = tempDir("movie");
    const std::string pattern = writeFrames(dir);
    writeMovie(listFrames(pattern, kindOf(pattern)), dir + "/m.mp4", 12, 0);
    const ProgramResult r = runProgram({"ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                                        "-show_entries", "stream=codec_name,width,height,r_frame_rate,nb_read_frames",
                                        "-of", "default=noprint_wrappers=1", dir + "/m.mp4"});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("codec_name=h264\n"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("width=64\n"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("height=48\n"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("r_frame_rate=12/1\n"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("nb_read_frames=5\n"), std::string::npos) << r.out;
    // Nothing left beside it: no temporary, no picture folder.
    int entries = 0;
    for (const auto& e : fs::directory_iterator(dir)) entries += e.path().filename().string()[0] == '.';
    EXPECT_EQ(entries, 0);
}

TEST(Movie, ALowerCrfKeepsMoreDetail)
{
    // The same frames at crf 10 and 40: x264 spends more bits at the lower factor and
    // the movie decodes closer to the frames (issue 27: the default 23 turned the
    // grain to blotches; ours is 18). Size is x264's own measure of what it kept.
    if (!hasProgram("ffmpeg") || !hasProgram("ffprobe")) GTEST_SKIP() << "ffmpeg is not installed";
    const std::string dir = tempDir("movie-crf");
    const std::string pattern = writeFrames(dir);
    writeMovie(listFrames(pattern, kindOf(pattern)), dir + "/fine.mp4", 12, 0, 10);
    writeMovie(listFrames(pattern, kindOf(pattern)), dir + "/coarse.mp4", 12, 0, 40);
    EXPECT_GT(fs::file_size(dir + "/fine.mp4"), fs::file_size(dir + "/coarse.mp4"));
    EXPECT_THROW(writeMovie(listFrames(pattern, kindOf(pattern)), dir + "/bad.mp4", 12, 0, 52), ValueError);
}

TEST(Movie, RefusedWithoutFfmpeg)
{
    const std::string dir = tempDir("noffmpeg");
    const std::string pattern = writeFrames(dir);
    const char* old = std::getenv("PATH");
    const std::string saved = old ? old : "";
    setenv("PATH", (dir + "/nothing-here").c_str(), 1);
    try {
        writeMovie(listFrames(pattern, kindOf(pattern)), dir + "/m.mp4", 24, 0);
        ADD_FAILURE() << "no error";
    } catch (const IoError& e) {
        EXPECT_EQ(std::string(e.what()), "cannot write '" + dir +
                                             "/m.mp4': ffmpeg is not installed (no ffmpeg on PATH; install the "
                                             "Debian package ffmpeg)");
    }
    setenv("PATH", saved.c_str(), 1);
    EXPECT_FALSE(fs::exists(dir + "/m.mp4"));
    EXPECT_THROW(writeMovie(listFrames(pattern, kindOf(pattern)), dir + "/m.mp4", 0, 0), ValueError);
}

TEST(PictureMemory, AHugeSheetOrMoviePictureIsRefusedBeforeAnyWork)
{
    // Issue 28: --width 65536 aborted inside OpenImageIO (movie) or ran out of memory
    // (sheet). A 65536-pixel-wide tile of the 64x48 frames is 49152 high: the sheet's
    // float RGB alone is 65536 · 49152 · 12 bytes = 36 GiB per column, and the movie's
    // picture as much: above half the physical memory of any machine this runs on
    // (asserted below, so the test cannot pass by accident on a huge one).
    const double picture = 65536.0 * 49152.0 * 15.0;
    ASSERT_GT(picture, double(defaultMemoryLimitBytes())) << "a machine with over 72 GiB of memory";
    const std::string dir = tempDir("huge");
    const std::string pattern = writeFrames(dir);
    try {
        writeContactSheet(listFrames(pattern, kindOf(pattern)), dir + "/sheet.png", 5, 65536);
        ADD_FAILURE() << "a 65536-pixel tile was not refused";
    } catch (const ResourceError& e) {
        EXPECT_NE(std::string(e.what()).find("contact sheet needs about"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("--width"), std::string::npos) << e.what();
    }
    if (hasProgram("ffmpeg")) {
        try {
            writeMovie(listFrames(pattern, kindOf(pattern)), dir + "/m.mp4", 24, 65536);
            ADD_FAILURE() << "a 65536-pixel movie picture was not refused";
        } catch (const ResourceError& e) {
            EXPECT_NE(std::string(e.what()).find("65536x49152 movie picture"), std::string::npos) << e.what();
        }
    }
    // Nothing written: only the five frames are there, no temporary, no picture folder.
    int entries = 0;
    for (const auto& e : fs::directory_iterator(dir)) entries += e.path().extension() != ".png" || e.path().filename().string()[0] == '.';
    EXPECT_EQ(entries, 0);
    EXPECT_FALSE(fs::exists(dir + "/sheet.png"));
}
