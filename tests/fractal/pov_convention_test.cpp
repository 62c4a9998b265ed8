// fractal.convention = "pov" (core/convention.h) on the set itself: at random points,
// Hamilton's inside test (the scalar kernel, both surface modes) under the mapped N
// and R against POV-Ray 3.7's inside test, written here from its documented
// behaviour (core/math/quaternion.cpp, JuliaFractalRules::Iterate and
// Z3FractalRules::Iterate: for i = 1..M, |z_{i−1}|² > Exit_Value is outside, then
// z ← z² + c or z³ + c; Exit_Value from core/shape/fractal.cpp, Compute_BBox).
// It checks the claim of the mapping that POV's own test of z₀ is implied by ours.

#include "core/convention.h"
#include "fractal/julia.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <functional>
#include <cstdio>
#include <random>

using namespace hamilton;
using namespace hamilton::fractal;

namespace {

/// POV-Ray's inside test of the 4D point p with the quaternion product of quat.h
/// (not formula.h's steps), and the smallest distance of a tested |z_k|² from
/// Exit_Value (a point closer than rounding to it is ambiguous).
bool povInside(const Quatd& p, const Quatd& c, bool cube, int maxIteration, double exitValue, double* margin)
{
    Quatd z = p;
    *margin = INFINITY;
    for (int i = 1; i <= maxIteration; ++i) {
        const double r2 = normSquared(z);
        *margin = std::min(*margin, std::abs(r2 - exitValue));
        if (r2 > exitValue) return false;
        z = (cube ? z * z * z : z * z) + c;
    }
    return true;
}

struct Case {
    const char* name;
    Quatd c;
    Formula formula;
    int maxIteration;
};

TEST(PovConvention, InsideExactlyWherePovRayIsInside)
{
    const Case cases[] = {
        {"classic sqr", Quatd(-0.291, -0.399, 0.339, 0.437), Formula::Z2, 10},
        {"dendrite sqr", Quatd(-0.2, 0.8, 0, 0), Formula::Z2, 6},
        {"classic cube", Quatd(-0.291, -0.399, 0.339, 0.437), Formula::Z3, 8},
        // |c| > 1: R = 2, the cap; |c| = 1.88 still implies the z₀ test (R² − R = 2).
        {"|c| = 1.2 sqr", Quatd(-1.2, 0, 0, 0), Formula::Z2, 12},
        {"|c| = 1.88 cube", Quatd(0.3, -1.5, 0.9, 0.6332), Formula::Z3, 5},
        {"c = 0 sqr", Quatd(0, 0, 0, 0), Formula::Z2, 4},
    };
    std::mt19937_64 rng(26);
    std::uniform_real_distribution<double> u(-2.2, 2.2);
    for (const Case& k : cases) {
        FractalParams f;
        f.convention = Convention::Pov;
        f.c = k.c;
        f.formula = k.formula;
        f.maxIterations = k.maxIteration;
        ASSERT_FALSE(conventionProblem(f)) << k.name;
        const double exitValue = povExitValue(f);
        FractalParams escape = f;
        escape.surface = SurfaceMode::Escape;
        // The unmatched reading (N = M, R = 4) for comparison: this test tells them apart.
        FractalParams naive = f;
        naive.convention = Convention::Hamilton;
        naive.bailout = 4.0;
        int inside = 0, tested = 0, differ = 0, differEscape = 0, differNaive = 0;
        for (int i = 0; i < 200000; ++i) {
            const Quatd p(u(rng), u(rng), u(rng), 0.5 * u(rng));
            double margin;
            const bool pov = povInside(p, k.c, k.formula == Formula::Z3, k.maxIteration, exitValue, &margin);
            if (margin < 1e-9 * exitValue) continue; // within rounding of Exit_Value
            ++tested;
            inside += pov;
            differ += pov != !iterate(p, f).escaped;
            differEscape += pov != (iterateEscape(p, escape).distance <= 0);
            differNaive += pov != !iterate(p, naive).escaped;
        }
        std::printf("  %-15s %d of %d inside; differ: %d, escape mode %d, R = 4 and N = M %d\n", k.name, inside,
                    tested, differ, differEscape, differNaive);
        // Some points inside (the |c| = 1.88 cube is a small set: 8 of 2·10⁵), and the
        // two conventions told apart on every row, so the comparison is not vacuous.
        EXPECT_GT(inside, 4) << k.name << ": the set should hold some of the points";
        EXPECT_EQ(differ, 0) << k.name;
        EXPECT_EQ(differEscape, 0) << k.name;
        EXPECT_GT(differNaive, 0) << k.name << ": the conventions should differ";
    }
}

// The hypercomplex functions under "pov" (core/convention.h): POV-Ray's inside test
// (core/math/hypercomplex.cpp, HypercomplexFunctionFractalRules::Iterate: for i = 1..M,
// |z_{i−1}|² > 16 is outside, then z ← f(z) + c, f the complex function on each of the
// two components a = (w − z) + i(x + y), b = (w + z) + i(x − y)), written here with
// std::complex, against our scalar kernel, at points of a box within |p₄| ≤ 4 (where
// POV-Ray's test of z₀, which Hamilton does not make, never fires); and the box
// beyond it refused at volume.bounds.
Quatd hyperApply(const Quatd& h, const std::function<std::complex<double>(std::complex<double>)>& fn)
{
    const std::complex<double> a = fn({h.w - h.z, h.x + h.y}), b = fn({h.w + h.z, h.x - h.y});
    return Quatd(0.5 * (a.real() + b.real()), 0.5 * (a.imag() + b.imag()), 0.5 * (a.imag() - b.imag()),
                 0.5 * (b.real() - a.real()));
}

TEST(PovConvention, HypercomplexFunctionsInsideWherePovRayIsInside)
{
    using C = std::complex<double>;
    struct FunctionCase {
        const char* name;
        Formula formula;
        std::function<C(C)> fn;
        Quatd c;
    };
    const FunctionCase cases[] = {
        {"exp", Formula::Exp, [](C z) { return std::exp(z); }, Quatd(-0.6, 0.2, 0.1, 0.3)},
        {"sin", Formula::Sin, [](C z) { return std::sin(z); }, Quatd(0.4, 0.3, -0.2, 0.1)},
        {"cosh", Formula::Cosh, [](C z) { return std::cosh(z); }, Quatd(-0.3, 0.5, 0.2, -0.1)},
        {"reciprocal", Formula::Reciprocal, [](C z) { return 1.0 / z; }, Quatd(-0.5, 0.4, 0.3, 0.2)},
    };
    constexpr int kM = 6;
    std::mt19937_64 rng(29);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    for (const FunctionCase& k : cases) {
        FractalParams f;
        f.convention = Convention::Pov;
        f.algebra = Algebra::Hypercomplex;
        f.formula = k.formula;
        f.c = k.c;
        f.maxIterations = kM;
        VolumeParams box; // [−1.5, 1.5]³ at w = 0: |p₄| ≤ 2.6
        ASSERT_FALSE(conventionProblem(f, &box)) << k.name;
        box.boundsMin = {-3, -3, -3};
        box.boundsMax = {3, 3, 3};
        const auto far = conventionProblem(f, &box);
        ASSERT_TRUE(far) << k.name;
        EXPECT_EQ(far->key, "volume.bounds");
        EXPECT_EQ(escapeLimits(f).iterations, kM - 1);
        EXPECT_EQ(escapeLimits(f).bailout, 4.0);
        int inside = 0, tested = 0, differ = 0;
        for (int i = 0; i < 40000; ++i) {
            const Quatd p(u(rng), u(rng), u(rng), 0.5 * u(rng)); // |p| ≤ √13 < 4
            Quatd z = p;
            bool pov = true, clear = true;
            for (int step = 1; step <= kM; ++step) {
                const double r2 = normSquared(z);
                // Near 16 rounding decides (the two texts round differently, and the
                // functions amplify it): such points are not compared.
                if (std::abs(r2 - 16.0) < 1e-6 * 16.0 || !std::isfinite(r2)) clear = false;
                if (r2 > 16.0) {
                    pov = false;
                    break;
                }
                z = hyperApply(z, k.fn) + k.c;
            }
            if (!clear) continue;
            ++tested;
            inside += pov;
            differ += pov != !iterate(p, f).escaped;
        }
        std::printf("  %-10s %d of %d inside; differ: %d\n", k.name, inside, tested, differ);
        EXPECT_GT(inside, 20) << k.name << ": the set should hold some of the points";
        EXPECT_GT(tested, 30000) << k.name;
        EXPECT_EQ(differ, 0) << k.name;
    }
}

} // namespace
