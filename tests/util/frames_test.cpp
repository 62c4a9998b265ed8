#include "util/error.h"
#include "util/frames.h"

#include <gtest/gtest.h>

namespace hamilton {
namespace {

TEST(FrameList, SingleFrameRangeAndStep)
{
    EXPECT_EQ(parseFrameList("5"), (std::vector<int>{5}));
    EXPECT_EQ(parseFrameList("1-4"), (std::vector<int>{1, 2, 3, 4}));
    EXPECT_EQ(parseFrameList("1-9x3"), (std::vector<int>{1, 4, 7}));
    EXPECT_EQ(parseFrameList("1-3,10-11"), (std::vector<int>{1, 2, 3, 10, 11}));
    EXPECT_EQ(parseFrameList("-2--1"), (std::vector<int>{-2, -1}));
    // Duplicates are dropped, the first occurrence keeps its place.
    EXPECT_EQ(parseFrameList("3,1-4"), (std::vector<int>{3, 1, 2, 4}));
}

TEST(FrameList, MalformedIsAnErrorNamingTheItem)
{
    for (const char* bad : {"", "a", "1-", "5-1", "1-5x0", "1-5x", "1,,2", "1-2-3"}) {
        EXPECT_THROW(parseFrameList(bad), ValueError) << bad;
    }
    try {
        parseFrameList("1-10,abc");
        FAIL();
    } catch (const ValueError& e) {
        EXPECT_STREQ(e.what(), "invalid frame list '1-10,abc' at 'abc': expected N, A-B or A-BxS, "
                               "comma-separated (e.g. 1-120x2,200)");
    }
}

TEST(FrameList, ReversedRangeSaysSo)
{
    try {
        parseFrameList("1-3,5-1");
        FAIL();
    } catch (const ValueError& e) {
        EXPECT_STREQ(e.what(), "invalid frame list '1-3,5-1' at '5-1': the range is reversed (5 > 1); write 1-5");
    }
}

TEST(FrameList, RunawayListIsRefusedBeforeAnyFrameIsListed)
{
    // 10^9 frames would take 4 GB as a vector (and four times that as a set):
    // the count is checked before anything is allocated.
    try {
        parseFrameList("1-1000000000");
        FAIL();
    } catch (const ValueError& e) {
        EXPECT_STREQ(e.what(), "frame list '1-1000000000' asks for more than 1000000 frames (the most one "
                               "command renders); split it into several commands or a farm");
    }
    // The limit counts items together, and the limit itself is allowed.
    EXPECT_THROW(parseFrameList("1-600000,600001-1200000"), ValueError);
    EXPECT_EQ(parseFrameList("1-1000000").size(), size_t(kMaxFrameListSize));
    EXPECT_EQ(parseFrameList("0-1999998x2").size(), size_t(kMaxFrameListSize));
}

TEST(FrameList, NegativeFramesRoundTripThroughPatterns)
{
    // Negative frames are supported on purpose (Blender and Nuke allow them):
    // the sign stands before the padded digits, and matching inverts it.
    const std::vector<int> frames = parseFrameList("-3-1");
    EXPECT_EQ(frames, (std::vector<int>{-3, -2, -1, 0, 1}));
    for (int f : frames) {
        const std::string name = expandFramePattern("f.####.exr", f);
        int back = 99;
        ASSERT_TRUE(matchFramePattern("f.####.exr", name, &back)) << name;
        EXPECT_EQ(back, f);
    }
    EXPECT_EQ(expandFramePattern("f.####.exr", -5), "f.-0005.exr");
}

TEST(FramePattern, HashesAndPrintf)
{
    EXPECT_EQ(expandFramePattern("out/a.####.exr", 7), "out/a.0007.exr");
    EXPECT_EQ(expandFramePattern("out/a.#.exr", 123), "out/a.123.exr");
    EXPECT_EQ(expandFramePattern("out/a.%04d.exr", 42), "out/a.0042.exr");
    EXPECT_EQ(expandFramePattern("out/a.%d.exr", 42), "out/a.42.exr");
    EXPECT_EQ(expandFramePattern("out/a_####.vdb", -3), "out/a_-0003.vdb");
    EXPECT_EQ(expandFramePattern("still.exr", 9), "still.exr");
    EXPECT_TRUE(hasFramePattern("a.%03d.exr"));
    EXPECT_FALSE(hasFramePattern("a%.exr"));
}

TEST(FramePattern, MatchIsTheInverseOfExpand)
{
    int frame = 0;
    EXPECT_TRUE(matchFramePattern("out/a.####.exr", "out/a.0012.exr", &frame));
    EXPECT_EQ(frame, 12);
    EXPECT_FALSE(matchFramePattern("out/a.####.exr", "out/a.12.exr", &frame));
    EXPECT_TRUE(matchFramePattern("a.%d.exr", "a.12345.exr", &frame));
    EXPECT_EQ(frame, 12345);
    EXPECT_FALSE(matchFramePattern("a.%d.exr", "b.1.exr", &frame));
    for (int f : {0, 1, 99, 1000, 123456}) {
        ASSERT_TRUE(matchFramePattern("x_%04d.vdb", expandFramePattern("x_%04d.vdb", f), &frame));
        EXPECT_EQ(frame, f);
    }
}

} // namespace
} // namespace hamilton
