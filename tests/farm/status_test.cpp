// Which frames of a sequence are done (farm/status.h): EXR headers that name
// the scene hash and the frame, as `hamilton render --resume` decides.

#include "util/frames.h"
#include "farm/status.h"
#include "fractal/volume.h"
#include "render/framebuffer.h"
#include "render/exr_output.h"
#include "render/renderer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

namespace hamilton::farm {
namespace {

namespace fs = std::filesystem;

class FarmStatus : public ::testing::Test {
protected:
    void SetUp() override
    {
        mDir = fs::temp_directory_path() / ("hamilton_farm_status_" + std::to_string(::getpid()));
        fs::remove_all(mDir);
        fs::create_directories(mDir);
        mPattern = (mDir / "f.####.exr").string();
    }
    void TearDown() override { fs::remove_all(mDir); }

    void write(int frame, const std::string& hash, int headerFrame, const std::string& mode = "volume",
               std::vector<std::pair<std::string, std::string>> extra = {})
    {
        extra.emplace_back("scene_hash", hash);
        extra.emplace_back("render_mode", mode);
        render::writeExr(expandFramePattern(mPattern, frame), render::Framebuffer(4, 3), extra, headerFrame);
    }

    fs::path mDir;
    std::string mPattern;
};

TEST_F(FarmStatus, AFrameOfAnotherSizeIsIncomplete)
{
    // The scene says the frame's size: a file that declares another is not that
    // frame, decided from its header.
    const std::string hash = "0123456789abcdef";
    write(1, hash, 1);  // 4x3
    const std::string path = expandFramePattern(mPattern, 1);
    EXPECT_EQ(exrFrameState(path, hash, 1, "", 4, 3), farm::FrameState::Done);
    EXPECT_EQ(exrFrameState(path, hash, 1, "", 5, 3), farm::FrameState::Incomplete);
    EXPECT_EQ(exrFrameState(path, hash, 1, "", 4, 30000), farm::FrameState::Incomplete);
}

TEST_F(FarmStatus, DoneMissingIncomplete)
{
    const std::string hash = "0123456789abcdef";
    write(1, hash, 1);
    write(2, hash, 2);
    write(3, "fedcba9876543210", 3);  // another scene (or other --set values)
    write(4, hash, 5);                // a file renamed from another frame
    std::ofstream(expandFramePattern(mPattern, 5)) << "not an image";
    write(8, hash, 8, "direct");  // --resume would not take a direct-mode frame either

    EXPECT_EQ(exrFrameState(expandFramePattern(mPattern, 1), hash, 1), farm::FrameState::Done);
    EXPECT_EQ(exrFrameState(expandFramePattern(mPattern, 3), hash, 3), farm::FrameState::Incomplete);
    EXPECT_EQ(exrFrameState(expandFramePattern(mPattern, 4), hash, 4), farm::FrameState::Incomplete);
    EXPECT_EQ(exrFrameState(expandFramePattern(mPattern, 5), hash, 5), farm::FrameState::Incomplete);
    EXPECT_EQ(exrFrameState(expandFramePattern(mPattern, 6), hash, 6), farm::FrameState::Missing);
    EXPECT_EQ(exrFrameState(expandFramePattern(mPattern, 8), hash, 8), farm::FrameState::Incomplete);
    // A requested VDB must exist too.
    const std::string vdb = (mDir / "v.####.vdb").string();
    EXPECT_EQ(exrFrameState(expandFramePattern(mPattern, 1), hash, 1, expandFramePattern(vdb, 1)),
              farm::FrameState::Incomplete);
    // ... and read back: a file that merely exists is not a volume.
    std::ofstream(expandFramePattern(vdb, 1)) << " BDV" << "vdb";  // a VDB's magic, cut short
    EXPECT_EQ(exrFrameState(expandFramePattern(mPattern, 1), hash, 1, expandFramePattern(vdb, 1)),
              farm::FrameState::Incomplete);
    FractalParams f;
    VolumeParams v;
    v.voxelSize = 3.0 / 32;
    fractal::writeVdb(expandFramePattern(vdb, 1), fractal::buildVolume(f, v), {f, v, 1});
    EXPECT_EQ(exrFrameState(expandFramePattern(mPattern, 1), hash, 1, expandFramePattern(vdb, 1)),
              farm::FrameState::Done);

    const farm::SequenceStatus s = exrSequenceStatus(mPattern, parseFrameList("1-7"), hash);
    std::ostringstream os;
    os << s;
    EXPECT_EQ(os.str(), "frames: 7 (1-7)\ndone: 2 (1-2)\nmissing: 2 (6-7)\nincomplete: 3 (3-5)\n");
    EXPECT_FALSE(s.isComplete());
}

TEST_F(FarmStatus, RenderSecondsFromTheHeader)
{
    write(1, "h", 1, "volume", {{"render_seconds", "1.25"}});
    write(2, "h", 2);
    EXPECT_EQ(exrRenderSeconds(expandFramePattern(mPattern, 1)), std::optional<double>(1.25));
    EXPECT_EQ(exrRenderSeconds(expandFramePattern(mPattern, 2)), std::nullopt);
    EXPECT_EQ(exrRenderSeconds(expandFramePattern(mPattern, 3)), std::nullopt);
}

} // namespace
} // namespace hamilton::farm
