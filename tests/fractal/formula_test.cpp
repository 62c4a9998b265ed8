// The formulas of fractal/formula.h (issue 26): z^n + c in polar form against an
// independent implementation (repeated Hamilton products, which for a power of
// one quaternion commute), its derivative, the analytic escape boundary for c = 0,
// the batched kernel against the scalar one for zn, and the degree every consumer
// reads.

#include "fractal/formula.h"
#include "fractal/julia.h"
#include "fractal/julia_batch.h"
#include "kernel_testing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace hamilton;
using namespace hamilton::fractal;

namespace {

/// z^k by k − 1 Hamilton products (z^k commutes with z, so the order is immaterial).
Quatd powerByProducts(const Quatd& z, int k)
{
    Quatd p = z;
    for (int i = 1; i < k; ++i) p = p * z;
    return p;
}

Quatd randomQuat(std::mt19937_64& rng)
{
    std::uniform_real_distribution<double> u(-1.5, 1.5);
    return {u(rng), u(rng), u(rng), u(rng)};
}

/// c = 0, escape mode, power n, N iterations, the default bailout R = 4.
FractalParams powerAtZero(double n, int iterations)
{
    FractalParams f;
    f.c = Quatd(0, 0, 0, 0);
    f.formula = Formula::Zn;
    f.power = n;
    f.maxIterations = iterations;
    f.surface = SurfaceMode::Escape;
    return f;
}

} // namespace

TEST(Formula, DegreeIsEachFormulasOwn)
{
    FractalParams f;
    f.formula = Formula::Z2;
    EXPECT_EQ(formulaDegree(f), 2.0);
    f.formula = Formula::Z3;
    EXPECT_EQ(formulaDegree(f), 3.0);
    f.formula = Formula::Zn;
    f.power = 5.5;
    EXPECT_EQ(formulaDegree(f), 5.5);
    // The batched kernel's smooth count takes its log base from the same place.
    EXPECT_FLOAT_EQ(KernelParams<float>::make(f).invLogDegree, float(1.0 / std::log(5.5)));
}

TEST(Formula, PowerMatchesRepeatedProductsForIntegerN)
{
    // One polar step costs sqrt, atan2, pow, sin and cos (each within an ulp or two
    // of the exact value) and their products: an error of a few ε |z|^n, against
    // the products' own few ε |z|^n. 64 ε (1.4e-14) relative to max(|z|^n, 1) leaves
    // a margin of about ten for both.
    std::mt19937_64 rng(26);
    const Quatd c(-0.291, -0.399, 0.339, 0.437);
    for (int k : {2, 3, 4}) {
        const PowerFormula form{double(k)};
        double worst = 0;
        for (int i = 0; i < 2000; ++i) {
            const Quatd z0 = randomQuat(rng);
            Quatd z = z0, dz(1, 0, 0, 0);
            form.step(z, dz, c);
            const Quatd expected = powerByProducts(z0, k) + c;
            const double scale = std::max(std::pow(norm(z0), k), 1.0);
            worst = std::max(worst, norm(z - expected) / scale);
        }
        EXPECT_LT(worst, 64 * 2.220446e-16) << "n = " << k;
    }
}

TEST(Formula, PowerTwoIsTheSquareFormulaToRounding)
{
    // The same orbit as z2 over ten steps (to rounding, grown by the orbit's
    // |f'| ≤ 2 R per step: 1e-12 relative), and the same |z'|: |2 z z'| = 2 |z| |z'|
    // for quaternions, which is n |z|^(n−1) |z'| at n = 2.
    std::mt19937_64 rng(2);
    const FractalParams base;
    FractalParams zn = base;
    zn.formula = Formula::Zn;
    zn.power = 2.0;
    int escaped = 0;
    for (int i = 0; i < 2000; ++i) {
        const Quatd z0 = randomQuat(rng);
        const JuliaSample a = iterate(z0, base), b = iterate(z0, zn);
        ASSERT_EQ(a.iterations, b.iterations) << z0;
        EXPECT_NEAR(b.zNorm / a.zNorm, 1.0, 1e-12) << z0;
        EXPECT_NEAR(b.dzNorm / a.dzNorm, 1.0, 1e-12) << z0;
        escaped += a.escaped;
    }
    EXPECT_GT(escaped, 500); // the comparison covers escaping orbits, not only bounded ones
}

TEST(Formula, PowerDerivativeIsTheGradientOfTheNormAtZero)
{
    // For c = 0, |z_N| = r^(n^N) exactly, so |∇|z_N|| = n^N r^(n^N − 1), which is
    // the running derivative n |z|^(n−1) |z'| multiplied out. Central differences of
    // |z_N| (step 1e-6: error ~1e-12 relative) must agree to 1e-6.
    for (double n : {2.5, 4.0, 5.5}) {
        const FractalParams f = powerAtZero(n, 2);
        const PowerFormula form{n};
        for (const Vec3d p : {Vec3d(0.6, 0.3, -0.2), Vec3d(-0.1, 0.9, 0.25)}) {
            const auto normAt = [&](const Vec3d& q) {
                Quatd z = slicePoint(f, q), dz(1, 0, 0, 0);
                for (int i = 0; i < f.maxIterations; ++i) form.step(z, dz, f.c);
                return std::sqrt(normSquared(z));
            };
            const double h = 1e-6;
            const Vec3d g((normAt(p + Vec3d(h, 0, 0)) - normAt(p - Vec3d(h, 0, 0))) / (2 * h),
                          (normAt(p + Vec3d(0, h, 0)) - normAt(p - Vec3d(0, h, 0))) / (2 * h),
                          (normAt(p + Vec3d(0, 0, h)) - normAt(p - Vec3d(0, 0, h))) / (2 * h));
            const JuliaSample s = iterateEscape(slicePoint(f, p), f);
            EXPECT_NEAR(s.dzNorm / length(g), 1.0, 1e-6) << "n = " << n << " at " << p;
        }
    }
}

TEST(Formula, PowerEscapeBoundaryAtZeroLiesAtTheRootOfTheBailout)
{
    // c = 0: |z_N| = r^(n^N), so ∂K_N is the sphere r₀ = R^(1/n^N). The escape-mode
    // value is negative half a voxel (3/512 world units) inside it, positive half a
    // voxel outside, and one Newton step r − s(r) from either lands within a voxel.
    const double h = 3.0 / 512.0;
    for (double n : {4.0, 5.5}) {
        const FractalParams f = powerAtZero(n, 2);
        const double r0 = std::pow(4.0, 1.0 / (n * n));
        const Vec3d u = Vec3d(0.3, -0.5, 0.8) / length(Vec3d(0.3, -0.5, 0.8));
        for (double r : {r0 - 0.5 * h, r0 + 0.5 * h}) {
            const double s = escapeDistance(f, u * r);
            EXPECT_EQ(s < 0, r < r0) << "n = " << n << ", r = " << r << ", s = " << s;
            EXPECT_NEAR(r - s, r0, h) << "n = " << n << ", r = " << r;
        }
    }
}

TEST(Formula, BatchedPowerMatchesTheScalarKernel)
{
    FractalParams f;
    f.formula = Formula::Zn;
    f.power = 3.5;
    f.c = Quatd(-0.4, 0.3, 0.2, 0.1);
    EXPECT_GT(fractal::testing::expectBatchedDoubleMatchesScalar(f, 50, "zn, n = 3.5"), 3000);
}
