// Number and count formatting (util/format.h).

#include "util/format.h"

#include <gtest/gtest.h>

namespace hamilton {
namespace {

TEST(CountOf, SingularWhereTheCountIsOne)
{
    EXPECT_EQ(countOf(1, "frame"), "1 frame");
    EXPECT_EQ(countOf(0, "frame"), "0 frames");
    EXPECT_EQ(countOf(3, "volume"), "3 volumes");
    EXPECT_EQ(countOf(-1, "light"), "-1 lights");
    EXPECT_EQ(countOf(2, "leaf", "leaves"), "2 leaves");
    EXPECT_EQ(countOf(1, "leaf", "leaves"), "1 leaf");
}

} // namespace
} // namespace hamilton
