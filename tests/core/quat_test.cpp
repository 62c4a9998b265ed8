// The quaternion algebra of quat.h: Hamilton's table, the group laws on random
// quaternions, inverse, division, normalize, exp/log/pow, and every bad input.

#include "util/error.h"
#include "core/quat.h"

#include "quat_testing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <string>

using namespace hamilton;
using hamilton::testing::expectValueError;
using hamilton::testing::maxAbsDiff;

namespace {

// Compile-time checks: the algebra is constexpr.
constexpr double kPi = 3.14159265358979323846;
constexpr Quatd kI{0, 1, 0, 0}, kJ{0, 0, 1, 0}, kK{0, 0, 0, 1};
static_assert(kI * kJ == kK, "ij = k");
static_assert(kI * kJ * kK == Quatd(-1), "ijk = -1");
static_assert(conjugate(Quatd(1, 2, 3, 4)) == Quatd(1, -2, -3, -4), "conjugate");
static_assert(normSquared(Quatd(1, 2, 3, 4)) == 30.0, "|q|^2");
static_assert(dot(Quatd(1, 2, 3, 4), Quatd(5, 6, 7, 8)) == 70.0, "dot");
static_assert(Quatd::zero().isZero() && !Quatd::identity().isZero(), "isZero");

template <typename T>
Quat<T> randomQuat(std::mt19937_64& rng)
{
    std::uniform_real_distribution<double> d(-1.0, 1.0);
    return Quat<T>(T(d(rng)), T(d(rng)), T(d(rng)), T(d(rng)));
}

template <typename T>
constexpr T eps() { return std::numeric_limits<T>::epsilon(); }

} // namespace

TEST(Quat, MultiplicationTableOfHamilton)
{
    const Quatd one(1), i = kI, j = kJ, k = kK;
    const Quatd basis[4] = {one, i, j, k};
    // table[r][c] = basis[r] * basis[c] (row times column), from Hamilton's rules.
    const Quatd table[4][4] = {{one, i, j, k}, {i, -one, k, -j}, {j, -k, -one, i}, {k, j, -i, -one}};
    for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) {
            EXPECT_EQ(basis[r] * basis[c], table[r][c]) << "row " << r << " col " << c;
        }
    }
    EXPECT_EQ(i * i, -one);
    EXPECT_EQ(j * j, -one);
    EXPECT_EQ(k * k, -one);
    EXPECT_EQ(i * j * k, -one);
}

TEST(Quat, DoesNotCommuteAndTheCommutatorIsTwiceTheCrossProduct)
{
    EXPECT_EQ(kI * kJ, kK);
    EXPECT_EQ(kJ * kI, -kK);
    EXPECT_NE(kI * kJ, kJ * kI);
    // pq − qp = 2 (0, vec(p) × vec(q)): real parts and the w-terms cancel.
    std::mt19937_64 rng(7);
    for (int n = 0; n < 1000; ++n) {
        const Quatd p = randomQuat<double>(rng), q = randomQuat<double>(rng);
        const Quatd expected = Quatd::pure(cross(p.vec(), q.vec()) * 2.0);
        // Each component is a sum of at most 8 products of numbers <= 1: 16 eps.
        EXPECT_LE(maxAbsDiff(p * q - q * p, expected), 16 * eps<double>());
    }
}

template <typename T>
class QuatTyped : public ::testing::Test {};
using Precisions = ::testing::Types<float, double>;
TYPED_TEST_SUITE(QuatTyped, Precisions, ::testing::internal::DefaultNameGenerator);

TYPED_TEST(QuatTyped, AssociativeAndNormIsMultiplicativeOnRandomQuaternions)
{
    using T = TypeParam;
    std::mt19937_64 rng(2024);
    for (int n = 0; n < 5000; ++n) {
        const Quat<T> p = randomQuat<T>(rng), q = randomQuat<T>(rng), r = randomQuat<T>(rng);
        // A product component sums 4 terms, so its rounding error is below 4 eps |p||q|
        // (Cauchy–Schwarz); two levels of products: 8 eps |p||q||r|, doubled for the
        // difference of the two orders.
        const T scale = norm(p) * norm(q) * norm(r);
        EXPECT_LE(maxAbsDiff((p * q) * r, p * (q * r)), 16 * eps<T>() * scale);
        // |pq| = |p||q|: relative error of one product and three norms, < 8 eps.
        EXPECT_NEAR(norm(p * q), norm(p) * norm(q), 8 * eps<T>() * norm(p) * norm(q));
    }
}

TYPED_TEST(QuatTyped, InverseGivesTheIdentityOnBothSides)
{
    using T = TypeParam;
    std::mt19937_64 rng(99);
    for (int n = 0; n < 5000; ++n) {
        const Quat<T> q = randomQuat<T>(rng);
        if (norm(q) < T(0.1)) continue; // well conditioned: the tolerance below is relative
        // conj/|q|² then a product: a few roundings of size eps each, < 8 eps per component.
        EXPECT_LE(maxAbsDiff(q * inverse(q), Quat<T>(1)), 8 * eps<T>());
        EXPECT_LE(maxAbsDiff(inverse(q) * q, Quat<T>(1)), 8 * eps<T>());
    }
}

TEST(Quat, InverseIsScaledAgainstUnderAndOverflow)
{
    // |q|² of these under- or overflows, but q⁻¹ itself is representable.
    for (double s : {1e-160, 1e-200, 1e160, 1e200}) {
        const Quatd q = Quatd(1, 2, 3, 4) * s;
        const Quatd inv = inverse(q);
        ASSERT_TRUE(inv.isFinite()) << s;
        EXPECT_LE(maxAbsDiff(q * inv, Quatd(1)), 8 * eps<double>()) << s;
    }
    // Exact values: (0 + 2i)⁻¹ = −i/2.
    EXPECT_EQ(inverse(Quatd(0, 2, 0, 0)), Quatd(0, -0.5, 0, 0));
    EXPECT_EQ(inverse(Quatf(4, 0, 0, 0)), Quatf(0.25f, 0, 0, 0));
}

TEST(Quat, ConjugateGivesTheSquaredNorm)
{
    const Quatd q(1, 2, 3, 4);
    EXPECT_EQ(q * conjugate(q), Quatd(30));
    EXPECT_EQ(conjugate(q) * q, Quatd(30));
    // (pq)* = q* p*.
    const Quatd p(0.5, -1, 2, 0.25);
    EXPECT_EQ(conjugate(p * q), conjugate(q) * conjugate(p));
}

TEST(Quat, LeftAndRightDivisionUndoMultiplication)
{
    std::mt19937_64 rng(5);
    for (int n = 0; n < 1000; ++n) {
        const Quatd a = randomQuat<double>(rng), b = randomQuat<double>(rng);
        if (norm(b) < 0.1) continue;
        // (a b⁻¹) b = a and b (b⁻¹ a) = a; condition number |b||b⁻¹| = 1, so 16 eps |a|.
        EXPECT_LE(maxAbsDiff(divRight(a, b) * b, a), 16 * eps<double>() * norm(a) + 1e-300);
        EXPECT_LE(maxAbsDiff(b * divLeft(a, b), a), 16 * eps<double>() * norm(a) + 1e-300);
    }
    // They differ because the product does not commute: i / j = i (−j) = −k, j⁻¹ i = k.
    EXPECT_EQ(divRight(kI, kJ), -kK);
    EXPECT_EQ(divLeft(kI, kJ), kK);
}

TEST(Quat, NormalizeGivesUnitLengthEvenForSubnormals)
{
    EXPECT_EQ(normalize(Quatd(0, 3, 0, 4)), Quatd(0, 0.6, 0, 0.8));
    EXPECT_EQ(normalize(Quatd(5e-324, 0, 0, 0)), Quatd(1, 0, 0, 0)); // smallest subnormal
    EXPECT_DOUBLE_EQ(normalize(Quatd(1e300, 0, 0, -1e300)).w, std::sqrt(0.5)); // no overflow
    std::mt19937_64 rng(11);
    for (int n = 0; n < 1000; ++n) {
        const Quatf q = randomQuat<float>(rng);
        EXPECT_NEAR(norm(normalize(q)), 1.0f, 2 * eps<float>());
    }
    EXPECT_TRUE(isUnit(Quatd(0, 0.6, 0, 0.8)));
    EXPECT_FALSE(isUnit(Quatd(0, 0.6, 0, 0.9)));
}

TEST(Quat, ZeroAndFinitenessPredicates)
{
    EXPECT_TRUE(Quatd(0, -0.0, 0, 0).isZero());
    EXPECT_FALSE(Quatd(0, 0, 0, 1e-300).isZero());
    EXPECT_TRUE(Quatd(1, 2, 3, 4).isFinite());
    EXPECT_FALSE(Quatd(1, std::numeric_limits<double>::quiet_NaN(), 3, 4).isFinite());
    EXPECT_FALSE(Quatf(1, 2, 3, -std::numeric_limits<float>::infinity()).isFinite());
}

TEST(Quat, ExpIsEulersFormula)
{
    // exp(θ u) = cos θ + u sin θ for a unit vector u; exp(a + v) = e^a exp(v).
    const Vec3d u = normalize(Vec3d(1, -2, 2));
    for (double theta : {0.0, 1e-12, 1e-5, 0.3, 1.5, 3.0, 10.0}) {
        // |u θ| is θ to within an ulp of θ, which moves cos and sin by as much: the
        // tolerance scales with max(1, θ).
        const double tol = 4 * eps<double>() * std::max(1.0, theta);
        const Quatd e = quatExp(Quatd::pure(u * theta));
        const Quatd expected(std::cos(theta), u * std::sin(theta));
        EXPECT_LE(maxAbsDiff(e, expected), tol) << theta;
        const Quatd e2 = quatExp(Quatd(0.5, u * theta));
        EXPECT_LE(maxAbsDiff(e2, expected * std::exp(0.5)), 2 * tol) << theta;
    }
    EXPECT_EQ(quatExp(Quatd(0, 0, 0, 0)), Quatd(1));
    // e^{iπ} = −1 (up to cos/sin rounding).
    EXPECT_LE(maxAbsDiff(quatExp(Quatd(0, kPi, 0, 0)), Quatd(-1)), 2 * eps<double>());
}

TEST(Quat, LogInvertsExpAndPowMatchesProducts)
{
    std::mt19937_64 rng(3);
    for (int n = 0; n < 1000; ++n) {
        const Quatd q = randomQuat<double>(rng);
        if (norm(q) < 0.1) continue;
        const double s = norm(q);
        // Condition of log/exp is modest away from 0 and from the negative real axis.
        EXPECT_LE(maxAbsDiff(quatExp(quatLog(q)), q), 32 * eps<double>() * s);
        EXPECT_LE(maxAbsDiff(quatPow(q, 2.0), q * q), 64 * eps<double>() * s * s);
        EXPECT_LE(maxAbsDiff(quatPow(q, 3.0), q * q * q), 128 * eps<double>() * s * s * s);
        EXPECT_LE(maxAbsDiff(quatPow(q, -1.0), inverse(q)), 64 * eps<double>() / s);
        const Quatd r = quatPow(q, 0.5);
        EXPECT_LE(maxAbsDiff(r * r, q), 64 * eps<double>() * s);
        EXPECT_GE(r.w, 0.0); // principal root
    }
    EXPECT_EQ(quatLog(Quatd(std::exp(2.0))), Quatd(2.0));
    // ln(−1) = πi (the documented choice of axis), so (−1)^½ = i.
    EXPECT_EQ(quatLog(Quatd(-1)), Quatd(0, kPi, 0, 0));
    EXPECT_LE(maxAbsDiff(quatPow(Quatd(-1), 0.5), kI), 2 * eps<double>());
    EXPECT_EQ(quatPow(Quatd::zero(), 2.0), Quatd::zero());
    // log of a unit quaternion is pure, half the rotation angle times the axis.
    const Quatd rot(std::cos(0.4), 0, std::sin(0.4), 0);
    EXPECT_LE(maxAbsDiff(quatLog(rot), Quatd(0, 0, 0.4, 0)), 2 * eps<double>());
    // Accurate for a tiny vector part (atan2, not acos): log(1 + 1e-10 j) ≈ 1e-10 j.
    EXPECT_NEAR(quatLog(Quatd(1, 0, 1e-10, 0)).y, 1e-10, 1e-25);
}

TEST(Quat, PrintsItself)
{
    std::ostringstream os;
    os << Quatd(1, -2, 0.5, 4);
    EXPECT_EQ(os.str(), "(1, -2, 0.5, 4)");
}

TEST(Quat, BadInputThrowsValueErrorWithExactMessages)
{
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    const Quatd zero = Quatd::zero();
    expectValueError([&] { inverse(zero); }, "inverse: zero quaternion");
    expectValueError([&] { inverse(Quatf::zero()); }, "inverse: zero quaternion");
    expectValueError([&] { inverse(Quatd(nan, 0, 0, 0)); }, "inverse: non-finite quaternion (nan, 0, 0, 0)");
    expectValueError([&] { inverse(Quatd(1e-310, 0, 0, 0)); }, "inverse: result overflows for (1e-310, 0, 0, 0)");
    expectValueError([&] { normalize(zero); }, "normalize: zero quaternion");
    expectValueError([&] { normalize(Quatf(0, inf, 0, 0)); }, "normalize: non-finite quaternion (0, inf, 0, 0)");
    expectValueError([&] { divRight(kI, zero); }, "divRight: zero quaternion");
    expectValueError([&] { divLeft(kI, zero); }, "divLeft: zero quaternion");
    expectValueError([&] { divLeft(kI, Quatd(0, 0, -inf, 0)); }, "divLeft: non-finite quaternion (0, 0, -inf, 0)");
    expectValueError([&] { quatExp(Quatd(0, 0, 0, nan)); }, "quatExp: non-finite quaternion (0, 0, 0, nan)");
    expectValueError([&] { quatExp(Quatd(1000, 0, 0, 0)); }, "quatExp: result overflows for (1000, 0, 0, 0)");
    expectValueError([&] { quatLog(zero); }, "quatLog: zero quaternion");
    expectValueError([&] { quatLog(Quatd(inf, 0, 0, 0)); }, "quatLog: non-finite quaternion (inf, 0, 0, 0)");
    expectValueError([&] { quatPow(zero, -1.0); }, "quatPow: zero quaternion to the power -1");
    expectValueError([&] { quatPow(zero, 0.0); }, "quatPow: zero quaternion to the power 0");
    expectValueError([&] { quatPow(kI, nan); }, "quatPow: non-finite power nan");
    expectValueError([&] { quatPow(Quatd(nan, 1, 2, 3), 2.0); }, "quatPow: non-finite quaternion (nan, 1, 2, 3)");
}

// The shared worst-error helpers let no NaN through: std::max(worst, NaN) would
// return worst, and a NaN error would pass any bound.
TEST(TestingHelpers, NanReachesTheBound)
{
    using hamilton::testing::nanMax;
    using hamilton::testing::nanMin;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(std::isnan(nanMax(0.0, nan)));
    EXPECT_TRUE(std::isnan(nanMax(nan, 0.0)));
    EXPECT_TRUE(std::isnan(nanMin(1.0, nan)));
    EXPECT_TRUE(std::isnan(nanMin(nan, 1.0)));
    EXPECT_EQ(nanMax(1.0, 2.0), 2.0);
    EXPECT_EQ(nanMin(1.0, 2.0), 1.0);
    for (int i = 0; i < 4; ++i) {
        const Quatd q(i == 0 ? nan : 0, i == 1 ? nan : 0, i == 2 ? nan : 0, i == 3 ? nan : 0);
        EXPECT_TRUE(std::isnan(maxAbsDiff(q, Quatd(0, 0, 0, 0)))) << "component " << i;
        EXPECT_TRUE(std::isnan(maxAbsDiff(Quatd(0, 0, 0, 0), q))) << "component " << i;
    }
    for (int i = 0; i < 3; ++i) {
        const Vec3d v(i == 0 ? nan : 0, i == 1 ? nan : 0, i == 2 ? nan : 0);
        EXPECT_TRUE(std::isnan(maxAbsDiff(v, Vec3d(0, 0, 0)))) << "component " << i;
    }
}
