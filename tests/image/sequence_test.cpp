// The inputs of `hamilton diff` (image/sequence.h): what an input names, the
// frames of a pattern or a directory, and the pairing of two sequences.

#include "image/sequence.h"

#include "image/compare.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace hamilton::image {
namespace {

namespace fs = std::filesystem;

class Sequence : public ::testing::Test {
protected:
    void SetUp() override
    {
        mDir = fs::path(HAMILTON_BINARY_DIR) / "tests" / "scratch" /
               ::testing::UnitTest::GetInstance()->current_test_info()->name();
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }

    /// Creates an empty file DIR/name (listing never reads the files).
    std::string touch(const std::string& name)
    {
        const fs::path p = mDir / name;
        fs::create_directories(p.parent_path());
        std::ofstream(p.string()) << "";
        return p.string();
    }
    std::string path(const std::string& name) const { return (mDir / name).string(); }

    fs::path mDir;
};

TEST_F(Sequence, KindOfAnInput)
{
    touch("a.exr");
    fs::create_directories(mDir / "shots");
    EXPECT_EQ(kindOf(path("img.####.exr")), InputKind::Pattern);
    EXPECT_EQ(kindOf(path("img.%04d.exr")), InputKind::Pattern);
    EXPECT_EQ(kindOf(path("shots")), InputKind::Directory);
    EXPECT_EQ(kindOf(path("a.exr")), InputKind::File);
    EXPECT_EQ(kindOf(path("missing.exr")), InputKind::File);
}

TEST_F(Sequence, APatternWithAMissingFrame)
{
    for (const char* name : {"a/img.0001.exr", "a/img.0002.exr", "a/img.0004.exr", "a/other.0003.exr",
                             "b/img.0001.exr", "b/img.0002.exr", "b/img.0003.exr", "b/img.0004.exr"})
        touch(name);
    const std::map<int, std::string> frames = listPattern(path("a/img.####.exr"));
    ASSERT_EQ(frames.size(), 3u);
    EXPECT_EQ(frames.at(1), path("a/img.0001.exr"));
    EXPECT_EQ(frames.count(3), 0u);
    EXPECT_EQ(frames.at(4), path("a/img.0004.exr"));

    const std::vector<FramePair> pairs =
        pairFrames(path("a/img.####.exr"), InputKind::Pattern, path("b/img.%04d.exr"), InputKind::Pattern);
    ASSERT_EQ(pairs.size(), 4u);
    EXPECT_EQ(pairs[0].frame, 1);
    EXPECT_EQ(pairs[0].a, path("a/img.0001.exr"));
    EXPECT_EQ(pairs[0].b, path("b/img.0001.exr"));
    EXPECT_EQ(pairs[0].missing, "");
    EXPECT_EQ(pairs[2].frame, 3);
    EXPECT_EQ(pairs[2].a, "");
    EXPECT_EQ(pairs[2].b, path("b/img.0003.exr"));
    EXPECT_EQ(pairs[2].missing, path("a/img.0003.exr") + " does not exist");
}

TEST_F(Sequence, ADirectoryIsMatchedByTheLastRunOfDigits)
{
    touch("d/shot2_beauty_0007.exr");
    touch("d/v3.take.0012.PNG");
    touch("d/notes_0001.txt");     // not an image
    touch("d/.hidden_0003.exr");   // hidden
    touch("d/nodigits.exr");       // no frame number
    touch("d/big_1234567890.exr"); // too many digits for a frame
    const std::map<int, std::string> frames = listDirectory(path("d"));
    ASSERT_EQ(frames.size(), 2u);
    EXPECT_EQ(frames.at(7), path("d/shot2_beauty_0007.exr"));
    EXPECT_EQ(frames.at(12), path("d/v3.take.0012.PNG"));

    touch("e/beauty_0001.exr");
    touch("e/beauty_0002.exr");
    const std::vector<FramePair> pairs = pairFrames(path("d"), InputKind::Directory, path("e"), InputKind::Directory);
    ASSERT_EQ(pairs.size(), 4u);  // frames 1, 2, 7, 12
    EXPECT_EQ(pairs[0].missing, "no file for frame 1 in " + path("d"));
    EXPECT_EQ(pairs[2].missing, "no file for frame 7 in " + path("e"));
}

TEST_F(Sequence, ImageFilesByExtension)
{
    EXPECT_TRUE(isImageFile("a/b.exr"));
    EXPECT_TRUE(isImageFile("B.TIFF"));
    EXPECT_TRUE(isImageFile("c.jpeg"));
    EXPECT_FALSE(isImageFile("notes.txt"));
    EXPECT_FALSE(isImageFile("scene.toml"));
    EXPECT_FALSE(isImageFile("exr"));
}

TEST_F(Sequence, TwoFilesForOneFrameAndEmptySequencesCannotBeCompared)
{
    touch("dup/a_1.exr");
    touch("dup/b_001.exr");
    try {
        listDirectory(path("dup"));
        FAIL() << "no IncomparableError";
    } catch (const IncomparableError& e) {
        EXPECT_EQ(e.reason(), path("dup") + " holds two files for frame 1: a_1.exr and b_001.exr");
    }
    fs::create_directories(mDir / "empty");
    touch("empty/readme.txt");
    try {
        listFrames(path("empty"), InputKind::Directory);
        FAIL() << "no IncomparableError";
    } catch (const IncomparableError& e) {
        EXPECT_EQ(e.reason(), "no numbered image files in " + path("empty"));
    }
    try {
        listFrames(path("none.####.exr"), InputKind::Pattern);
        FAIL() << "no IncomparableError";
    } catch (const IncomparableError& e) {
        EXPECT_EQ(e.reason(), "no files match " + path("none.####.exr"));
    }
}

TEST_F(Sequence, ComparisonPairsOfImagesAndSequences)
{
    // Two images: one pair, no frame. Two sequences: pairFrames. One of each: refused,
    // naming which is which.
    const std::string a = touch("a.exr"), b = touch("b.exr");
    touch("s/img.0001.exr");
    touch("s/img.0002.exr");
    const std::vector<FramePair> single = comparisonPairs(a, b);
    ASSERT_EQ(single.size(), 1u);
    EXPECT_FALSE(single[0].frame.has_value());
    EXPECT_EQ(single[0].a, a);
    EXPECT_EQ(single[0].b, b);
    const std::vector<FramePair> frames = comparisonPairs(path("s/img.####.exr"), path("s"));
    ASSERT_EQ(frames.size(), 2u);
    EXPECT_EQ(frames[1].frame, 2);
    try {
        (void)comparisonPairs(a, path("s/img.####.exr"));
        ADD_FAILURE() << "an image against a sequence was compared";
    } catch (const IncomparableError& e) {
        EXPECT_EQ(std::string(e.what()), "cannot compare: " + a + " is one image, " + path("s/img.####.exr") +
                                             " is a sequence");
    }
}

} // namespace
} // namespace hamilton::image
