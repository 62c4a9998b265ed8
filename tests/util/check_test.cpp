// HAMILTON_CHECK (util/check.h): aborts with the expression and its place where
// checks are on (no NDEBUG), and costs nothing in Release, where the expression is
// not even evaluated.

#include "util/check.h"

#include <gtest/gtest.h>

namespace hamilton {
namespace {

int gEvaluations = 0;

bool countedFalse()
{
    ++gEvaluations;
    return false;
}

TEST(Check, AbortsWithTheExpressionWhereChecksAreOnAndIsFreeInRelease)
{
    gEvaluations = 0;
    if (kChecksEnabled) {
        EXPECT_DEATH(HAMILTON_CHECK(1 + 1 == 3), "hamilton: check failed: 1 \\+ 1 == 3 at .*check_test.cpp:[0-9]+");
        HAMILTON_CHECK(2 + 2 == 4); // a true one passes
    } else {
        HAMILTON_CHECK(countedFalse()); // not evaluated: no abort, no call
        EXPECT_EQ(gEvaluations, 0);
    }
}

} // namespace
} // namespace hamilton
