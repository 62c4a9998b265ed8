// The summary of `hamilton farm status --summary` (farm/summary.h): time per
// frame from the mtimes of consecutive frames within a chunk, and the text.

#include "farm/summary.h"

#include "util/frames.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include <unistd.h>

namespace hamilton::farm {
namespace {

namespace fs = std::filesystem;

class FarmSummary : public ::testing::Test {
protected:
    void SetUp() override
    {
        mDir = fs::temp_directory_path() / ("hamilton_farm_summary_" + std::to_string(::getpid()));
        fs::remove_all(mDir);
        fs::create_directories(mDir);
        mPattern = (mDir / "f.####.exr").string();
        // One instant per test: every mtime is an offset from it, so the
        // intervals are exactly the offsets' differences however long the
        // writes between them take.
        mBase = fs::file_time_type::clock::now() - std::chrono::hours(1);
    }
    void TearDown() override { fs::remove_all(mDir); }

    /// Writes frame `frame` with an mtime `seconds` after the test's base instant.
    void writeAt(int frame, double seconds)
    {
        const std::string path = expandFramePattern(mPattern, frame);
        std::ofstream(path) << "exr";
        fs::last_write_time(path, mBase + std::chrono::duration_cast<fs::file_time_type::duration>(
                                              std::chrono::duration<double>(seconds)));
    }

    fs::path mDir;
    fs::file_time_type mBase;
    std::string mPattern;
};

TEST_F(FarmSummary, MtimeIntervalsWithinChunksOnly)
{
    // Chunk {1,2,3}: frames 1, 2, 3 at 0 s, 4 s, 10 s. Chunk {4,5,6}: 4 not done,
    // 5 and 6 at 100 s and 103 s. Chunk {7}: one frame, no interval.
    writeAt(1, 0);
    writeAt(2, 4);
    writeAt(3, 10);
    writeAt(4, 50);  // on disk but not done: it breaks the run
    writeAt(5, 100);
    writeAt(6, 103);
    writeAt(7, 200);
    const std::vector<double> intervals =
        mtimeIntervals(mPattern, {{1, 2, 3}, {4, 5, 6}, {7}}, {1, 2, 3, 5, 6, 7});
    ASSERT_EQ(intervals.size(), 3u);
    EXPECT_NEAR(intervals[0], 4.0, 1e-3);
    EXPECT_NEAR(intervals[1], 6.0, 1e-3);
    EXPECT_NEAR(intervals[2], 3.0, 1e-3);
    // A done frame whose file is gone breaks the run too.
    EXPECT_TRUE(mtimeIntervals(mPattern, {{8, 9}}, {8, 9}).empty());
}

TEST_F(FarmSummary, TextOfAnIncompleteSequence)
{
    Sequence seq;
    seq.sceneFile = "/scenes/a.toml";
    seq.hash = "0123456789abcdef";
    seq.frames = {1, 2, 3, 4};
    seq.output = mPattern;
    SequenceStatus status;
    status.done = {1, 2};
    status.missing = {4};
    status.incomplete = {3};
    writeAt(1, 0);
    writeAt(2, 2.5);
    EXPECT_EQ(statusSummary(seq, status, 2),
              "scene: /scenes/a.toml\n"
              "scene_hash: 0123456789abcdef\n"
              "output: " + mPattern + "\n"
              "frames: 4 (1-4)\ndone: 2 (1-2)\nmissing: 1 (4)\nincomplete: 1 (3)\n"
              "failed: 3-4\n"
              "complete: no\n"
              "time_per_frame: median 2.500 s, mean 2.500 s, min 2.500 s, max 2.500 s over 1 frame "
              "(build, render and write: file mtimes of consecutive frames within a chunk)\n");
}

} // namespace
} // namespace hamilton::farm
