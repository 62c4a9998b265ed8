// fractal.convention's mapping (core/convention.h) against POV-Ray 3.7's numbers,
// derived here by hand from its source (facts only):
//  - core/shape/fractal.cpp, Fractal::Compute_BBox: quaternions R = min(1 + |c| + 1e-7, 2),
//    Exit_Value = R² + 1e-7 (Fractal_Tolerance = 1e-7);
//  - core/math/quaternion.cpp, JuliaFractalRules::Iterate and Z3FractalRules::Iterate:
//    i = 1..Num_Iterations, |z_{i−1}|² > Exit_Value tested before each step, so
//    z₀…z_{M−1} are tested: our N = M − 1.

#include "core/convention.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hamilton {
namespace {

FractalParams pov(const Quatd& c, int maxIteration)
{
    FractalParams f;
    f.convention = Convention::Pov;
    f.c = c;
    f.maxIterations = maxIteration;
    return f;
}

TEST(Convention, HamiltonIsTheParametersThemselves)
{
    FractalParams f;
    f.maxIterations = 7;
    f.bailout = 3.25;
    const EscapeLimits l = escapeLimits(f);
    EXPECT_EQ(l.iterations, 7);
    EXPECT_EQ(l.bailout, 3.25);
    EXPECT_FALSE(conventionProblem(f));
}

TEST(Convention, PovIteratesOneStepFewerAndBailsOutAtOnePlusNormC)
{
    // The classic c: |c|² = 0.291² + 0.399² + 0.339² + 0.437² = 0.549772.
    const Quatd classic(-0.291, -0.399, 0.339, 0.437);
    const double normC = std::sqrt(0.549772);
    FractalParams f = pov(classic, 10);
    f.bailout = 99.0; // not read under "pov"
    const EscapeLimits l = escapeLimits(f);
    EXPECT_EQ(l.iterations, 9);
    const double r = 1.0 + normC + 1e-7;
    EXPECT_NEAR(l.bailout * l.bailout, r * r + 1e-7, 1e-15);
    EXPECT_NEAR(l.bailout, 1.7414663, 1e-7); // 1 + |c| = 1.7414662 (+ 1e-7 and 0.5e-7 / R)
    EXPECT_NEAR(povExitValue(f), r * r + 1e-7, 1e-15);
    EXPECT_FALSE(conventionProblem(f));
    // The same for every quaternion formula: Compute_BBox reads only the algebra.
    f.formula = Formula::Z3;
    EXPECT_EQ(escapeLimits(f).bailout, l.bailout);
    EXPECT_EQ(escapeLimits(f).iterations, 9);
}

TEST(Convention, PovBailoutIsCappedAtTwo)
{
    // |c| = 1.5: 1 + |c| > 2, so R = 2 and Exit_Value = 4 + 1e-7.
    const FractalParams f = pov(Quatd(0, 1.5, 0, 0), 20);
    EXPECT_NEAR(escapeLimits(f).bailout, std::sqrt(4.0 + 1e-7), 1e-15);
    EXPECT_EQ(escapeLimits(f).iterations, 19);
    // c = 0: R = 1 + 1e-7 (the tolerance is there for this c), the unit ball.
    const FractalParams zero = pov(Quatd(0, 0, 0, 0), 5);
    EXPECT_NEAR(escapeLimits(zero).bailout, std::sqrt((1 + 1e-7) * (1 + 1e-7) + 1e-7), 1e-15);
}

TEST(Convention, PovRefusesWhatItCannotMatch)
{
    // M = 1 tests z₀ alone (N would be 0).
    const auto one = conventionProblem(pov(Quatd(0, 0, 0, 0), 1));
    ASSERT_TRUE(one);
    EXPECT_EQ(one->key, "fractal.max_iterations");
    EXPECT_NE(one->message.find("got 1"), std::string::npos) << one->message;
    EXPECT_FALSE(conventionProblem(pov(Quatd(0, 0, 0, 0), 2)));
    // R = 2: R² − R = 2, so |c| = 2 still implies the z₀ test and 2.5 does not.
    EXPECT_TRUE(povStartTestImplied(pov(Quatd(0, 2, 0, 0), 10)));
    EXPECT_FALSE(povStartTestImplied(pov(Quatd(0, 2.5, 0, 0), 10)));
    const auto far = conventionProblem(pov(Quatd(1.5, 2, 0, 0), 10));
    ASSERT_TRUE(far);
    EXPECT_EQ(far->key, "fractal.c");
    EXPECT_NE(far->message.find("|c| = 2.5"), std::string::npos) << far->message;
}

TEST(Convention, InHamiltonConventionKeepsTheSet)
{
    const FractalParams f = pov(Quatd(-0.2, 0.8, 0, 0), 12);
    const FractalParams h = inHamiltonConvention(f);
    EXPECT_EQ(h.convention, Convention::Hamilton);
    EXPECT_EQ(h.maxIterations, 11);
    EXPECT_EQ(h.bailout, escapeLimits(f).bailout);
    EXPECT_EQ(escapeLimits(h).bailout, escapeLimits(f).bailout);
}

} // namespace
} // namespace hamilton
