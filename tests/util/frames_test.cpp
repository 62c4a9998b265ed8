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
