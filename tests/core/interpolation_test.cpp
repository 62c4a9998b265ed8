// Interpolation of orientations: slerp (exact endpoints, unit norm, constant angular
// speed, shortest arc, Imath as oracle, nearly parallel and opposite inputs), nlerp,
// squad, the C¹ orientation spline through non-uniform keys, scalar helpers, bad input.

#include "util/error.h"
#include "core/interpolation.h"
#include "core/rotation.h"

#include <Imath/ImathQuat.h>
#include "quat_testing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>

using namespace hamilton;
using hamilton::testing::expectValueError;
using hamilton::testing::maxAbsDiff;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = std::numeric_limits<double>::epsilon();

Quatd randomRotation(std::mt19937_64& rng)
{
    std::normal_distribution<double> g;
    return normalize(Quatd(g(rng), g(rng), g(rng), g(rng)));
}

} // namespace

TEST(Slerp, EndpointsAreExactAndTheResultIsUnit)
{
    std::mt19937_64 rng(1);
    for (int n = 0; n < 1000; ++n) {
        const Quatd a = randomRotation(rng), b = randomRotation(rng);
        const Quatd bNear = dot(a, b) < 0 ? -b : b; // the representative nearer a
        EXPECT_EQ(slerp(a, b, 0.0), a);
        EXPECT_EQ(slerp(a, b, 1.0), bNear);
        for (double t = 0; t <= 1.0; t += 0.125) {
            // A sum of two products with weights <= 1: a few eps from unit.
            EXPECT_NEAR(norm(slerp(a, b, t)), 1.0, 4 * kEps);
        }
    }
    const Quatf af = normalize(Quatf(1, 2, 3, 4)), bf = normalize(Quatf(-4, 1, 0, 2));
    EXPECT_EQ(slerp(af, bf, 0.0f), af);
    EXPECT_NEAR(norm(slerp(af, bf, 0.3f)), 1.0f, 4 * std::numeric_limits<float>::epsilon());
}

TEST(Slerp, ConstantAngularSpeedAlongTheShortestArc)
{
    std::mt19937_64 rng(2);
    for (int n = 0; n < 500; ++n) {
        const Quatd a = randomRotation(rng), b = randomRotation(rng);
        const double total = angleBetween(a, b); // in [0, π]: the shorter way round
        for (double t = 0; t <= 1.0; t += 0.0625) {
            // The angle travelled is proportional to t and the remainder to 1 − t.
            const Quatd s = slerp(a, b, t);
            EXPECT_NEAR(angleBetween(a, s), t * total, 1e-13);
            EXPECT_NEAR(angleBetween(s, b), (1 - t) * total, 1e-13);
        }
        // Equal steps turn by equal angles.
        const double step = angleBetween(slerp(a, b, 0.2), slerp(a, b, 0.3));
        EXPECT_NEAR(step, 0.1 * total, 1e-13);
        EXPECT_NEAR(angleBetween(slerp(a, b, 0.7), slerp(a, b, 0.8)), step, 1e-13);
    }
    // Shortest arc: identity to −(90° about z) (the same rotation as +90°) goes through
    // +45° about z, not 135° about −z.
    const Quatd a = Quatd::identity();
    const Quatd b = -quatFromAxisAngle(Vec3d(0, 0, 1), kPi / 2);
    const Quatd mid = slerp(a, b, 0.5);
    EXPECT_NEAR(angleBetween(mid, quatFromAxisAngle(Vec3d(0, 0, 1), kPi / 4)), 0.0, 1e-15);
    EXPECT_NEAR(angleBetween(a, mid), kPi / 4, 1e-15);
}

TEST(Slerp, AgreesWithImathShortestArc)
{
    std::mt19937_64 rng(3);
    for (int n = 0; n < 2000; ++n) {
        const Quatd a = randomRotation(rng), b = randomRotation(rng);
        const Imath::Quatd ia(a.w, a.x, a.y, a.z), ib(b.w, b.x, b.y, b.z);
        for (double t : {0.0, 0.1, 0.25, 0.5, 0.8, 1.0}) {
            const Quatd ours = slerp(a, b, t);
            const Imath::Quatd theirs = Imath::slerpShortestArc(ia, ib, t);
            // Both compute the same weights with different formulas (Imath: Kahan's
            // angle between unit vectors); each is within a few eps of the true value.
            EXPECT_LE(maxAbsDiff(ours, Quatd(theirs.r, theirs.v.x, theirs.v.y, theirs.v.z)), 8 * kEps)
                << a << ' ' << b << ' ' << t;
        }
    }
}

TEST(Slerp, StableForNearlyParallelAndNearlyOppositeInputs)
{
    const Quatd a = normalize(Quatd(0.2, 0.4, -0.5, 0.7));
    const Vec3d axis = normalize(Vec3d(1, 2, 3));
    for (double angle : {0.0, 1e-300, 1e-12, 1e-8, 1e-5}) {
        const Quatd b = a * quatFromAxisAngle(axis, angle);
        for (double t : {0.0, 0.3, 0.5, 1.0}) {
            // The exact answer: a turned by t·angle about the same axis.
            const Quatd expected = a * quatFromAxisAngle(axis, t * angle);
            const Quatd s = slerp(a, b, t);
            ASSERT_TRUE(s.isFinite()) << angle;
            EXPECT_LE(maxAbsDiff(s, expected), 4 * kEps) << angle << ' ' << t;
            // b ≈ −a is the same rotation, so it is the nearly parallel case again.
            EXPECT_LE(maxAbsDiff(slerp(a, -b, t), expected), 4 * kEps) << angle << ' ' << t;
        }
    }
    // Rotations 180° apart (dot = 0) are as far apart as they get: well conditioned.
    const Quatd c = a * quatFromAxisAngle(axis, kPi);
    EXPECT_NEAR(angleBetween(a, slerp(a, c, 0.5)), kPi / 2, 1e-14);
}

TEST(Nlerp, NormalisedChordBetweenTheSameEndpoints)
{
    std::mt19937_64 rng(4);
    for (int n = 0; n < 500; ++n) {
        const Quatd a = randomRotation(rng), b = randomRotation(rng);
        // By symmetry the midpoints of nlerp and slerp coincide.
        EXPECT_LE(maxAbsDiff(nlerp(a, b, 0.5), slerp(a, b, 0.5)), 4 * kEps);
        EXPECT_NEAR(norm(nlerp(a, b, 0.3)), 1.0, 2 * kEps);
        EXPECT_LE(angleBetween(nlerp(a, b, 1.0), b), 1e-7);
    }
    // Not constant speed: with φ the 4D angle between a and b, the chord point
    // (1 − t) a + t b lies at the 4D angle atan2(t sin φ, 1 − t + t cos φ) from a, and
    // the rotation angle is twice that, less than slerp's t·2φ for 0 < t < 1/2.
    const Quatd a = Quatd::identity(), b = quatFromAxisAngle(Vec3d(1, 0, 0), 0.9 * kPi);
    const double phi = 0.45 * kPi, t = 0.25;
    const double expected = 2 * std::atan2(t * std::sin(phi), 1 - t + t * std::cos(phi));
    EXPECT_NEAR(angleBetween(a, nlerp(a, b, t)), expected, 1e-14);
    EXPECT_LT(expected, t * 2 * phi - 0.05);
}

TEST(Squad, EndpointsAndTheSlerpSpecialCase)
{
    const Quatd q0 = normalize(Quatd(1, 0.2, 0.1, 0)), q1 = normalize(Quatd(0.5, 0.5, -0.3, 0.2));
    const Quatd s0 = normalize(Quatd(0.9, 0.3, 0.0, 0.1)), s1 = normalize(Quatd(0.6, 0.4, -0.2, 0.3));
    EXPECT_EQ(squad(q0, s0, s1, q1, 0.0), q0);
    EXPECT_EQ(squad(q0, s0, s1, q1, 1.0), q1);
    // With inner control points equal to the ends, SQUAD is slerp.
    for (double t : {0.1, 0.5, 0.9}) {
        EXPECT_LE(maxAbsDiff(squad(q0, q0, q1, q1, t), slerp(q0, q1, t)), 4 * kEps);
    }
}

TEST(ScalarHelpers, LerpHermiteAndBesselTangent)
{
    EXPECT_EQ(lerp(0.1, 0.7, 0.0), 0.1);
    EXPECT_EQ(lerp(0.1, 0.7, 1.0), 0.7);
    EXPECT_DOUBLE_EQ(lerp(2.0, 4.0, 0.25), 2.5);
    // The Hermite cubic reproduces a cubic: p(t) = t³ on [1, 3] from values and slopes.
    const auto p = [](double t) { return t * t * t; };
    const auto dp = [](double t) { return 3 * t * t; };
    for (double u : {0.0, 0.2, 0.5, 1.0}) {
        EXPECT_NEAR(hermite(p(1), dp(1), p(3), dp(3), 2.0, u), p(1 + 2 * u), 1e-13);
    }
    // The Bessel tangent is exact for parabolas: p = t² at 0, 1, 3 has p'(1) = 2.
    EXPECT_DOUBLE_EQ(besselTangent(0.0, 0.0, 1.0, 1.0, 3.0, 9.0), 2.0);
}

namespace {

/// Keys at uneven times with orientations of moderate mutual angle (< 90°).
std::vector<OrientationKey<double>> unevenKeys()
{
    const double times[5] = {0.0, 0.3, 1.5, 2.0, 4.0};
    const Vec3d angles[5] = {{0.1, 0.2, 0.3}, {0.5, -0.4, 0.9}, {1.2, 0.3, 0.2}, {0.8, 0.9, -0.5}, {-0.2, 0.4, 0.1}};
    std::vector<OrientationKey<double>> keys;
    for (int i = 0; i < 5; ++i) {
        keys.push_back({times[i], quatFromEuler(angles[i], EulerOrder::ZYX, EulerFrame::Intrinsic)});
    }
    keys[3].orientation = -keys[3].orientation; // the spline must fix the hemisphere
    return keys;
}

/// Body-frame angular velocity 2 log(q(t0)* q(t1)) / (t1 − t0) (radians per time unit).
Vec3d chordVelocity(const Quatd& q0, const Quatd& q1, double dt)
{
    Quatd rel = conjugate(q0) * q1;
    if (rel.w < 0) rel = -rel;
    return quatLog(rel).vec() * (2.0 / dt);
}

/// One-sided angular velocities at t from the left and from the right, each Richardson
/// extrapolated from steps h and h/2 so the truncation error is O(h²) (not O(h)).
std::pair<Vec3d, Vec3d> oneSidedVelocities(const std::function<Quatd(double)>& f, double t, double h)
{
    const auto left = [&](double s) { return chordVelocity(f(t - s), f(t), s); };
    const auto right = [&](double s) { return chordVelocity(f(t), f(t + s), s); };
    return {left(h / 2) * 2.0 - left(h), right(h / 2) * 2.0 - right(h)};
}

} // namespace

TEST(OrientationSpline, PassesThroughItsKeysAndHoldsOutside)
{
    const auto input = unevenKeys();
    const OrientationSpline<double> spline(input);
    ASSERT_EQ(spline.keys().size(), input.size());
    for (size_t i = 0; i < input.size(); ++i) {
        EXPECT_EQ(spline.evaluate(input[i].time), spline.keys()[i].orientation) << i;
        EXPECT_LE(angleBetween(spline.evaluate(input[i].time), input[i].orientation), 1e-15) << i;
    }
    EXPECT_EQ(spline.evaluate(-5.0), spline.keys().front().orientation);
    EXPECT_EQ(spline.evaluate(99.0), spline.keys().back().orientation);
    for (double t = 0; t <= 4.0; t += 0.01) EXPECT_NEAR(norm(spline.evaluate(t)), 1.0, 8 * kEps) << t;
    // One key: constant.
    const OrientationSpline<double> one({{2.0, Quatd(0, 0, 2, 0)}});
    EXPECT_EQ(one.evaluate(0.0), Quatd(0, 0, 1, 0));
    EXPECT_EQ(one.evaluate(7.0), Quatd(0, 0, 1, 0));
}

TEST(OrientationSpline, TwoKeysGiveSlerp)
{
    const Quatd a = normalize(Quatd(1, 0.3, -0.2, 0.1)), b = normalize(Quatd(0.2, 0.9, 0.1, -0.4));
    const OrientationSpline<double> spline({{1.0, a}, {3.0, b}});
    for (double u = 0; u <= 1.0; u += 0.1) {
        // A Bézier curve with control points evenly on one geodesic runs along it at
        // constant speed; only rounding separates it from slerp.
        EXPECT_LE(maxAbsDiff(spline.evaluate(1.0 + 2.0 * u), slerp(a, b, u)), 1e-14) << u;
    }
}

TEST(OrientationSpline, RotationsAboutOneAxisReduceToTheScalarHermiteSpline)
{
    // Rotations about z commute, so slerp interpolates the angle linearly and the
    // spline is the scalar cubic Hermite curve of the angles with Bessel tangents
    // (one-sided chords at the ends): a closed-form check of the middle of segments.
    const double t[4] = {0.0, 0.5, 2.0, 2.5};
    const double th[4] = {0.1, 0.9, -0.4, 0.3};
    std::vector<OrientationKey<double>> keys;
    for (int i = 0; i < 4; ++i) keys.push_back({t[i], quatFromAxisAngle(Vec3d(0, 0, 1), th[i])});
    const OrientationSpline<double> spline(keys);
    double m[4];
    m[0] = (th[1] - th[0]) / (t[1] - t[0]);
    m[3] = (th[3] - th[2]) / (t[3] - t[2]);
    for (int i = 1; i < 3; ++i) m[i] = besselTangent(t[i - 1], th[i - 1], t[i], th[i], t[i + 1], th[i + 1]);
    for (int i = 0; i < 3; ++i) {
        const double h = t[i + 1] - t[i];
        for (double u : {0.1, 0.37, 0.5, 0.8}) {
            const double angle = hermite(th[i], m[i], th[i + 1], m[i + 1], h, u);
            const Quatd expected = quatFromAxisAngle(Vec3d(0, 0, 1), angle);
            EXPECT_LE(angleBetween(spline.evaluate(t[i] + u * h), expected), 1e-14) << i << ' ' << u;
        }
    }
}

TEST(OrientationSpline, AngularVelocityIsContinuousAtInteriorKeys)
{
    const auto input = unevenKeys();
    const OrientationSpline<double> spline(input);
    const auto f = [&](double t) { return spline.evaluate(t); };
    // The documented tangent: ω_i = 2 (h_i c_{i−1} + h_{i−1} c_i)/(h_{i−1} + h_i) with
    // chords c = log(q_i* q_{i+1}) / h; body frame, radians per time unit.
    const auto& k = spline.keys();
    // h = 1e-4: Richardson leaves O(h²) ~ 1e-8 × |third derivative| (< 100 here), and
    // rounding adds ~ eps/h ~ 1e-12; 1e-5 is a safe bound for both.
    const double h = 1e-4, tol = 1e-5;
    for (size_t i = 1; i + 1 < k.size(); ++i) {
        const auto [left, right] = oneSidedVelocities(f, k[i].time, h);
        EXPECT_LE(maxAbsDiff(left, right), tol) << "key " << i << ": " << left << " vs " << right;
        const double h0 = k[i].time - k[i - 1].time, h1 = k[i + 1].time - k[i].time;
        const Vec3d c0 = chordVelocity(k[i - 1].orientation, k[i].orientation, h0);
        const Vec3d c1 = chordVelocity(k[i].orientation, k[i + 1].orientation, h1);
        const Vec3d expected = (c0 * h1 + c1 * h0) / (h0 + h1);
        EXPECT_LE(maxAbsDiff(left, expected), tol) << "key " << i;
        // The contrast that makes this test able to fail: piecewise slerp through the
        // same keys has a corner there, of the size of the chord change (> 0.1).
        EXPECT_GT(maxAbsDiff(c0, c1), 0.1) << "key " << i;
    }
    // Inside a segment the velocity is smooth as well (a C^∞ curve): same test.
    const auto [l, r] = oneSidedVelocities(f, 1.1, h);
    EXPECT_LE(maxAbsDiff(l, r), tol);
}

TEST(OrientationSpline, FloatInstantiation)
{
    const OrientationSpline<float> spline({{0.0f, Quatf()}, {1.0f, normalize(Quatf(1, 1, 0, 0))},
                                           {3.0f, normalize(Quatf(1, 1, 1, 0))}});
    EXPECT_EQ(spline.evaluate(1.0f), spline.keys()[1].orientation);
    EXPECT_NEAR(norm(spline.evaluate(2.2f)), 1.0f, 1e-6f);
}

TEST(Interpolation, BadInputThrowsValueErrorWithExactMessages)
{
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const Quatd a, b = normalize(Quatd(1, 1, 0, 0));
    expectValueError([&] { slerp(Quatd(2, 0, 0, 0), b, 0.5); }, "slerp: not a unit quaternion (2, 0, 0, 0) (|q| = 2)");
    expectValueError([&] { slerp(Quatf(), Quatf(0, 0, 0.5f, 0), 0.5f); },
                     "slerp: not a unit quaternion (0, 0, 0.5, 0) (|q| = 0.5)");
    expectValueError([&] { slerp(a, Quatd(nan, 0, 0, 0), 0.5); }, "slerp: non-finite quaternion (nan, 0, 0, 0)");
    expectValueError([&] { slerp(a, b, nan); }, "slerp: non-finite parameter nan");
    expectValueError([&] { nlerp(a, Quatd(0, nan, 0, 0), 0.5); }, "nlerp: non-finite quaternion (0, nan, 0, 0)");
    expectValueError([&] { nlerp(a, Quatd::zero(), 1.0); }, "nlerp: zero quaternion");
    expectValueError([&] { nlerp(a, b, std::numeric_limits<double>::infinity()); }, "nlerp: non-finite parameter inf");
    expectValueError([&] { squad(a, a, Quatd(0, 0, 0, 3), b, 0.5); }, "squad: not a unit quaternion (0, 0, 0, 3) (|q| = 3)");
    using Keys = std::vector<OrientationKey<double>>;
    expectValueError([] { OrientationSpline<double>(Keys{}); }, "OrientationSpline: no keys");
    expectValueError([&] { OrientationSpline<double>(Keys{{0, a}, {1, b}, {1, a}}); },
                     "OrientationSpline: key times must increase strictly, key 2 at 1 after 1");
    expectValueError([&] { OrientationSpline<double>(Keys{{0, a}, {nan, b}}); },
                     "OrientationSpline: non-finite time nan at key 1");
    expectValueError([&] { OrientationSpline<double>(Keys{{0, a}, {1, Quatd::zero()}}); },
                     "OrientationSpline: zero quaternion at key 1");
    expectValueError([&] { OrientationSpline<double>(Keys{{0, Quatd(nan, 0, 0, 0)}}); },
                     "OrientationSpline: non-finite quaternion (nan, 0, 0, 0) at key 0");
    const OrientationSpline<double> spline(Keys{{0, a}, {1, b}});
    expectValueError([&] { spline.evaluate(nan); }, "OrientationSpline::evaluate: non-finite parameter nan");
}
