// Rotations of rotation.h: the report's examples, q v q* against matrices (ours and
// Imath's), Shepperd's matrix → quaternion at every trace, axis–angle, Euler angles in
// all 12 orders, intrinsic and extrinsic, up to and at the singularities, gimbal lock
// (the Jacobian rank drops to 2), the angle between orientations, and bad input.

#include "util/error.h"
#include "core/rotation.h"

#include <Imath/ImathQuat.h>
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

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr EulerFrame kFrames[2] = {EulerFrame::Intrinsic, EulerFrame::Extrinsic};

/// A rotation uniformly distributed over SO(3) (a normalised 4D Gaussian), w >= 0.
Quatd randomRotation(std::mt19937_64& rng)
{
    std::normal_distribution<double> g;
    Quatd q(g(rng), g(rng), g(rng), g(rng));
    q = normalize(q);
    return q.w < 0 ? -q : q;
}

Vec3d randomVector(std::mt19937_64& rng)
{
    std::uniform_real_distribution<double> d(-1.0, 1.0);
    return {d(rng), d(rng), d(rng)};
}

/// The elementary rotation matrix about coordinate axis `axis` written out by hand
/// (an implementation independent of the quaternion code).
Mat3d axisMatrix(int axis, double a)
{
    const double c = std::cos(a), s = std::sin(a);
    Mat3d m;
    if (axis == 0) m = Mat3d{{{1, 0, 0}, {0, c, -s}, {0, s, c}}};
    if (axis == 1) m = Mat3d{{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}};
    if (axis == 2) m = Mat3d{{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}};
    return m;
}

double maxAbsDiff(const Mat3d& a, const Mat3d& b)
{
    double e = 0;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) e = hamilton::testing::nanMax(e, std::abs(a(i, j) - b(i, j)));
    }
    return e;
}

/// The order with the axes named in reverse (xyz → zyx; proper orders are palindromes).
EulerOrder reversed(EulerOrder o)
{
    const std::string n = eulerOrderName(o);
    return parseEulerOrder(std::string{n[2], n[1], n[0]});
}

/// The middle angles at which an order is singular (gimbal lock).
std::vector<double> singularMiddleAngles(EulerOrder o)
{
    return isProperEuler(o) ? std::vector<double>{0.0, kPi} : std::vector<double>{-kPi / 2, kPi / 2};
}

} // namespace

TEST(Rotation, ReportExamples)
{
    // 180° about z gives k; cos(π/2) rounds to 6.1e-17, hence the tolerance of 1e-16.
    EXPECT_LE(maxAbsDiff(quatFromAxisAngle(Vec3d(0, 0, 1), kPi), Quatd(0, 0, 0, 1)), 1e-16);
    // 90° about z gives (1 + k)/√2; the axis is normalised first.
    const Quatd q90 = quatFromAxisAngle(Vec3d(0, 0, 5), kPi / 2);
    EXPECT_LE(maxAbsDiff(q90, Quatd(1, 0, 0, 1) / std::sqrt(2.0)), kEps);
    // ...which turns x into y and y into −x.
    EXPECT_LE(maxAbsDiff(rotate(q90, Vec3d(1, 0, 0)), Vec3d(0, 1, 0)), 2 * kEps);
    EXPECT_LE(maxAbsDiff(rotate(q90, Vec3d(0, 1, 0)), Vec3d(-1, 0, 0)), 2 * kEps);
}

TEST(Rotation, RotateEqualsConjugationAndMatrixAndImath)
{
    std::mt19937_64 rng(1);
    for (int n = 0; n < 2000; ++n) {
        const Quatd q = randomRotation(rng);
        const Vec3d v = randomVector(rng);
        const Vec3d byRotate = rotate(q, v);
        const Vec3d byProduct = (q * Quatd::pure(v) * inverse(q)).vec();
        const Mat3d m = toMatrix3(q);
        const Vec3d byMatrix = m * v;
        // Imath acts on row vectors (v M), so its matrix is our transpose; it is an
        // independent implementation of the same formula.
        const Imath::M33d im = Imath::Quatd(q.w, q.x, q.y, q.z).toMatrix33();
        const Imath::V3d iv = Imath::V3d(v.x, v.y, v.z) * im;
        // Each path is a few dozen roundings of numbers <= √3: 16 eps.
        EXPECT_LE(maxAbsDiff(byRotate, byProduct), 16 * kEps);
        EXPECT_LE(maxAbsDiff(byRotate, byMatrix), 16 * kEps);
        EXPECT_LE(maxAbsDiff(byMatrix, Vec3d(iv.x, iv.y, iv.z)), 16 * kEps);
        for (int i = 0; i < 3; ++i) {
            // Ours renormalises q first (one more rounding of each component): 8 eps.
            for (int j = 0; j < 3; ++j) EXPECT_NEAR(m(i, j), im[j][i], 8 * kEps);
        }
        EXPECT_NEAR(m.determinant(), 1.0, 8 * kEps);
        EXPECT_LE(maxAbsDiff(m.transposed() * m, Mat3d::identity()), 8 * kEps);
        // A non-unit q gives the rotation of q/|q|.
        EXPECT_LE(maxAbsDiff(toMatrix3(q * 3.5), m), 8 * kEps);
        // Composition: the matrix of a product is the product of the matrices.
        const Quatd p = randomRotation(rng);
        EXPECT_LE(maxAbsDiff(toMatrix3(p * q), toMatrix3(p) * m), 16 * kEps);
    }
}

TEST(Rotation, Matrix4IsTheHomogeneousMatrix3)
{
    const Quatd q = normalize(Quatd(0.3, -0.2, 0.9, 0.1));
    const Mat3d m3 = toMatrix3(q);
    const Mat4d m4 = toMatrix4(q);
    for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) {
            const double expected = (i < 3 && j < 3) ? m3(i, j) : double(i == j);
            EXPECT_EQ(m4(i, j), expected) << i << ' ' << j;
        }
    }
    const Vec3d p(1, 2, 3);
    EXPECT_LE(maxAbsDiff(m4.transformPoint(p), rotate(q, p)), 16 * kEps);
}

TEST(Rotation, ShepperdRecoversTheQuaternionAtEveryTrace)
{
    std::mt19937_64 rng(2);
    std::vector<Quatd> cases;
    for (int n = 0; n < 2000; ++n) cases.push_back(randomRotation(rng));
    // Each of Shepperd's four branches (largest of w, x, y, z), the identity, exactly
    // 180° (trace −1, where the trace-only formula divides by zero), and 180° − 1e-7.
    for (const Vec3d axis : {Vec3d(1, 0, 0), Vec3d(0, 1, 0), Vec3d(0, 0, 1), Vec3d(1, 1, 1),
                             Vec3d(-1, 2, 0.5)}) {
        for (double angle : {0.0, 1e-9, 1.0, 2.5, kPi - 1e-7, kPi}) {
            cases.push_back(quatFromAxisAngle(axis, angle));
        }
    }
    for (const Quatd& q0 : cases) {
        const Quatd q = q0.w < 0 ? -q0 : q0;
        const Quatd back = quatFromMatrix(toMatrix3(q));
        EXPECT_GE(back.w, 0.0);
        // At w = 0 exactly, q and −q both have w >= 0: compare rotations there.
        const Quatd aligned = dot(back, q) < 0 ? -back : back;
        // Each branch divides by a root >= 1/2 of matrix entries with error ~4 eps.
        EXPECT_LE(maxAbsDiff(aligned, q), 8 * kEps) << q;
    }
}

TEST(Rotation, AxisAngleRoundTrip)
{
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> angleDist(1e-3, kPi - 1e-3);
    for (int n = 0; n < 2000; ++n) {
        const Vec3d axis = normalize(randomVector(rng));
        const double angle = angleDist(rng);
        const AxisAngle<double> aa = toAxisAngle(quatFromAxisAngle(axis, angle));
        EXPECT_NEAR(aa.angle, angle, 8 * kEps);
        // The axis is v/|v| with |v| = sin(θ/2) >= 5e-4: error ~ eps / sin(θ/2).
        EXPECT_LE(maxAbsDiff(aa.axis, axis), 8 * kEps / std::sin(angle / 2)) << aa;
        // The same rotation the other way round: θ' = 2π − θ about −u.
        const AxisAngle<double> other = toAxisAngle(quatFromAxisAngle(axis, 2 * kPi - angle));
        EXPECT_NEAR(other.angle, angle, 16 * kEps);
        EXPECT_LE(maxAbsDiff(other.axis, -axis), 16 * kEps / std::sin(angle / 2));
    }
    // Near 0 and π the atan2 form stays accurate.
    EXPECT_NEAR(toAxisAngle(quatFromAxisAngle(Vec3d(0, 1, 0), 1e-7)).angle, 1e-7, 1e-22);
    EXPECT_NEAR(toAxisAngle(quatFromAxisAngle(Vec3d(0, 1, 0), kPi - 1e-7)).angle, kPi - 1e-7, 4 * kEps);
    const AxisAngle<double> id = toAxisAngle(Quatd::identity());
    EXPECT_EQ(id.angle, 0.0);
    EXPECT_EQ(id.axis, Vec3d(1, 0, 0));
    // Matrix → quaternion → axis–angle: 90° about y from the hand-written matrix.
    const AxisAngle<double> fromM = toAxisAngle(quatFromMatrix(axisMatrix(1, kPi / 2)));
    EXPECT_NEAR(fromM.angle, kPi / 2, 4 * kEps);
    EXPECT_LE(maxAbsDiff(fromM.axis, Vec3d(0, 1, 0)), 4 * kEps);
}

TEST(Rotation, ChainMatrixQuaternionAxisAngleEulerAndBack)
{
    // M → q → axis–angle → q → Euler (each convention) → q → M gives M back, in double
    // and in float (tolerances: a few dozen roundings of numbers <= 1 at each precision).
    std::mt19937_64 rng(9);
    for (int n = 0; n < 200; ++n) {
        const Quatd q0 = randomRotation(rng);
        const Mat3d m = toMatrix3(q0);
        const Mat3f mf = toMatrix3(Quatf(q0));
        for (const auto& e : kEulerOrderNames) {
            for (EulerFrame frame : kFrames) {
                const AxisAngle<double> aa = toAxisAngle(quatFromMatrix(m));
                const Vec3d angles = toEuler(quatFromAxisAngle(aa.axis, aa.angle), e.order, frame);
                EXPECT_LE(maxAbsDiff(toMatrix3(quatFromEuler(angles, e.order, frame)), m), 1e-14);
                const AxisAngle<float> af = toAxisAngle(quatFromMatrix(mf));
                const Vec3f anglesF = toEuler(quatFromAxisAngle(af.axis, af.angle), e.order, frame);
                const Mat3f back = toMatrix3(quatFromEuler(anglesF, e.order, frame));
                for (int i = 0; i < 3; ++i) {
                    for (int j = 0; j < 3; ++j) EXPECT_NEAR(back(i, j), mf(i, j), 2e-6f);
                }
            }
        }
    }
}

TEST(Euler, NamesParseAndPrint)
{
    int proper = 0;
    for (const auto& e : kEulerOrderNames) {
        EXPECT_EQ(parseEulerOrder(e.name), e.order);
        EXPECT_STREQ(eulerOrderName(e.order), e.name);
        std::ostringstream os;
        os << e.order;
        EXPECT_EQ(os.str(), e.name);
        const auto axes = eulerAxes(e.order);
        EXPECT_NE(axes[0], axes[1]);
        EXPECT_NE(axes[1], axes[2]);
        proper += isProperEuler(e.order);
    }
    EXPECT_EQ(proper, 6);
    EXPECT_EQ(eulerAxes(EulerOrder::ZXY), (std::array<int, 3>{2, 0, 1}));
    EXPECT_EQ(parseEulerFrame("intrinsic"), EulerFrame::Intrinsic);
    EXPECT_EQ(parseEulerFrame("extrinsic"), EulerFrame::Extrinsic);
    EXPECT_STREQ(eulerFrameName(EulerFrame::Extrinsic), "extrinsic");
}

TEST(Euler, DefinitionMatchesHandWrittenMatrixProducts)
{
    // Intrinsic (a0, a1, a2) about (i, j, k) is R_i(a0) R_j(a1) R_k(a2); extrinsic is
    // R_k(a2) R_j(a1) R_i(a0), built here from explicit cos/sin matrices.
    std::mt19937_64 rng(4);
    for (const auto& e : kEulerOrderNames) {
        const auto ax = eulerAxes(e.order);
        for (int n = 0; n < 50; ++n) {
            const Vec3d a = randomVector(rng) * 3.0;
            const Mat3d r0 = axisMatrix(ax[0], a.x), r1 = axisMatrix(ax[1], a.y), r2 = axisMatrix(ax[2], a.z);
            const Mat3d intrinsic = toMatrix3(quatFromEuler(a, e.order, EulerFrame::Intrinsic));
            const Mat3d extrinsic = toMatrix3(quatFromEuler(a, e.order, EulerFrame::Extrinsic));
            EXPECT_LE(maxAbsDiff(intrinsic, r0 * r1 * r2), 16 * kEps) << e.name;
            EXPECT_LE(maxAbsDiff(extrinsic, r2 * r1 * r0), 16 * kEps) << e.name;
            // Intrinsic xyz (a, b, c) is extrinsic zyx (c, b, a).
            const Quatd rev = quatFromEuler(Vec3d(a.z, a.y, a.x), reversed(e.order), EulerFrame::Extrinsic);
            EXPECT_LE(angleBetween(quatFromEuler(a, e.order, EulerFrame::Intrinsic), rev), 1e-14);
        }
    }
}

TEST(Euler, RoundTripsOnRandomRotationsInAll24Conventions)
{
    std::mt19937_64 rng(5);
    for (const auto& e : kEulerOrderNames) {
        const bool proper = isProperEuler(e.order);
        for (EulerFrame frame : kFrames) {
            for (int n = 0; n < 500; ++n) {
                // quaternion → Euler → quaternion: the same rotation.
                const Quatd q = randomRotation(rng);
                const Vec3d a = toEuler(q, e.order, frame);
                EXPECT_LE(angleBetween(quatFromEuler(a, e.order, frame), q), 1e-13) << e.name << ' ' << frame;
                // The documented ranges.
                EXPECT_LE(std::abs(a.x), kPi);
                EXPECT_LE(std::abs(a.z), kPi);
                if (proper) {
                    EXPECT_GE(a.y, 0.0);
                    EXPECT_LE(a.y, kPi);
                } else {
                    EXPECT_LE(std::abs(a.y), kPi / 2);
                }
                // matrix → quaternion → Euler as well.
                const Vec3d b = toEuler(quatFromMatrix(toMatrix3(q)), e.order, frame);
                EXPECT_LE(maxAbsDiff(a, b), 1e-12);
                // Euler → quaternion → Euler: the same angles away from the singularities
                // (middle angle at least 0.01 from them; error ~ eps / sin(distance)).
                std::uniform_real_distribution<double> outer(-kPi + 1e-3, kPi - 1e-3);
                std::uniform_real_distribution<double> middle(proper ? 0.01 : -kPi / 2 + 0.01,
                                                              proper ? kPi - 0.01 : kPi / 2 - 0.01);
                const Vec3d angles(outer(rng), middle(rng), outer(rng));
                const Vec3d back = toEuler(quatFromEuler(angles, e.order, frame), e.order, frame);
                EXPECT_LE(maxAbsDiff(back, angles), 1e-11) << e.name << ' ' << frame << ' ' << angles;
            }
        }
    }
}

TEST(Euler, RoundTripsWithin1e6OfEverySingularity)
{
    // Near gimbal lock the angles are ill-conditioned but the rotation is not: compare
    // rotations. Offsets from 0 to 1e-6 in both directions, including exactly singular.
    std::mt19937_64 rng(6);
    std::uniform_real_distribution<double> outer(-kPi, kPi);
    for (const auto& e : kEulerOrderNames) {
        for (EulerFrame frame : kFrames) {
            for (double singular : singularMiddleAngles(e.order)) {
                for (double offset : {0.0, 1e-15, -1e-15, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6, -1e-6}) {
                    for (int n = 0; n < 20; ++n) {
                        const Vec3d angles(outer(rng), singular + offset, outer(rng));
                        const Quatd q = quatFromEuler(angles, e.order, frame);
                        const Vec3d a = toEuler(q, e.order, frame);
                        ASSERT_TRUE(a.isFinite());
                        EXPECT_LE(angleBetween(quatFromEuler(a, e.order, frame), q), 1e-14)
                            << e.name << ' ' << frame << ' ' << angles << " -> " << a;
                        // The middle angle itself stays well determined, folded into its
                        // range: (a, π + δ, c) is (a ± π, π − δ, c ± π) for proper orders,
                        // (a, π/2 + δ, c) is (a ± π, π/2 − δ, c ± π) for Tait–Bryan.
                        double mid = angles.y;
                        if (isProperEuler(e.order)) {
                            mid = std::abs(mid);
                            if (mid > kPi) mid = 2 * kPi - mid;
                        } else if (mid > kPi / 2) {
                            mid = kPi - mid;
                        } else if (mid < -kPi / 2) {
                            mid = -kPi - mid;
                        }
                        EXPECT_NEAR(a.y, mid, 1e-12) << e.name << ' ' << frame << ' ' << angles;
                        const Quatf qf(q);
                        const Vec3f af = toEuler(qf, e.order, frame);
                        // Float: each angle (up to π) carries about an ulp, 2.4e-7, and the
                        // composed products a few more; up to 2e-6 is seen, 1e-5 bounds it.
                        EXPECT_LE(angleBetween(quatFromEuler(af, e.order, frame), qf), 1e-5f) << e.name;
                    }
                }
            }
        }
    }
    // Exactly at the lock the third angle is set to 0 (the documented convention).
    const Vec3d locked = toEuler(quatFromEuler(Vec3d(0.3, kPi / 2, 0.5), EulerOrder::XYZ,
                                               EulerFrame::Intrinsic),
                                 EulerOrder::XYZ, EulerFrame::Intrinsic);
    EXPECT_NEAR(locked.x, 0.8, 1e-7);
    EXPECT_EQ(locked.z, 0.0);
}

TEST(Euler, GimbalLockLosesOneDegreeOfFreedom)
{
    // Intrinsic xyz with the middle angle 90°: Ry(90°) carries z onto x, so
    // Rx(a) Ry(90°) Rz(c) = Rx(a + c) Ry(90°); only a + c matters.
    const auto xyz = [](double a, double c) {
        return quatFromEuler(Vec3d(a, kPi / 2, c), EulerOrder::XYZ, EulerFrame::Intrinsic);
    };
    EXPECT_LE(angleBetween(xyz(0.3, 0.5), xyz(0.7, 0.1)), 1e-15);
    EXPECT_LE(angleBetween(xyz(0.3, 0.5), xyz(-1.2, 2.0)), 1e-15);
    EXPECT_NEAR(angleBetween(xyz(0.3, 0.5), xyz(0.3, 0.6)), 0.1, 1e-14);

    // In every convention, at every singular middle angle, exactly one of a ± c is
    // lost: moving a by d and c by ∓d leaves the rotation unchanged for one sign.
    for (const auto& e : kEulerOrderNames) {
        for (EulerFrame frame : kFrames) {
            for (double mid : singularMiddleAngles(e.order)) {
                const auto r = [&](double a, double c) { return quatFromEuler(Vec3d(a, mid, c), e.order, frame); };
                const bool sumKept = angleBetween(r(0.2, 0.9), r(0.6, 0.5)) < 1e-14;
                const bool diffKept = angleBetween(r(0.2, 0.9), r(0.6, 1.3)) < 1e-14;
                EXPECT_TRUE(sumKept != diffKept) << e.name << ' ' << frame << ' ' << mid;
            }
        }
    }
}

namespace {

/// det(JᵀJ) of the 4×3 Jacobian of f at x by central differences (h = 1e-6: truncation
/// error ~h² = 1e-12, rounding ~eps/h = 2e-10 in each entry).
double gramDeterminant(const std::function<Quatd(const Vec3d&)>& f, const Vec3d& x)
{
    const double h = 1e-6;
    Quatd col[3];
    for (int k = 0; k < 3; ++k) {
        Vec3d xp = x, xm = x;
        xp[k] += h;
        xm[k] -= h;
        col[k] = (f(xp) - f(xm)) / (2 * h);
    }
    Mat3d g;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) g(i, j) = dot(col[i], col[j]);
    }
    return g.determinant();
}

} // namespace

TEST(Euler, JacobianRankDropsToTwoAtGimbalLockButNotForComposedQuaternions)
{
    // ∂q/∂a_k = ½ q_partial e_k q_rest, so the Gram matrix of the Jacobian is ¼ times
    // the Gram matrix of the three rotation axes (in a common frame); their triple
    // product is cos a1 for Tait–Bryan and sin a1 for proper orders. Hence
    //     det(JᵀJ) = cos² a1 / 64   or   sin² a1 / 64,
    // which vanishes at the lock: rank 2.
    for (const auto& e : kEulerOrderNames) {
        const bool proper = isProperEuler(e.order);
        for (EulerFrame frame : kFrames) {
            const auto f = [&](const Vec3d& a) { return quatFromEuler(a, e.order, frame); };
            for (double a1 : {0.0, 0.4, 1.0, kPi / 2, 2.0, kPi}) {
                const double s = proper ? std::sin(a1) : std::cos(a1);
                EXPECT_NEAR(gramDeterminant(f, Vec3d(0.7, a1, -0.3)), s * s / 64, 1e-9)
                    << e.name << ' ' << frame << ' ' << a1;
            }
            // At the lock: rank exactly 2 (the first two columns stay independent:
            // their 2×2 Gram determinant is 1/16 · sin² of the angle between axes = 1/16).
            const double lock = singularMiddleAngles(e.order)[1];
            EXPECT_NEAR(gramDeterminant(f, Vec3d(0.7, lock, -0.3)), 0.0, 1e-9);
        }
    }
    // Composing a small rotation onto the locked orientation, q_lock · exp(u/2), moves
    // in all three directions: det(JᵀJ) = (½)^6 = 1/64 at u = 0, wherever q_lock is.
    const Quatd qLock = quatFromEuler(Vec3d(0.3, kPi / 2, 0.5), EulerOrder::XYZ, EulerFrame::Intrinsic);
    const auto composed = [&](const Vec3d& u) { return qLock * quatExp(Quatd::pure(u * 0.5)); };
    EXPECT_NEAR(gramDeterminant(composed, Vec3d(0, 0, 0)), 1.0 / 64, 1e-9);
}

TEST(Rotation, AngleBetweenOrientations)
{
    std::mt19937_64 rng(8);
    for (int n = 0; n < 1000; ++n) {
        const Quatd q = randomRotation(rng);
        const Vec3d axis = normalize(randomVector(rng));
        for (double angle : {1e-8, 0.5, 3.0, kPi}) {
            const Quatd p = q * quatFromAxisAngle(axis, angle);
            // Accurate to a few eps absolute, and relatively for tiny angles.
            EXPECT_NEAR(angleBetween(q, p), angle, 16 * kEps + 1e-7 * angle);
            EXPECT_NEAR(angleBetween(q, -p), angle, 16 * kEps + 1e-7 * angle);
            EXPECT_NEAR(angleBetween(p * 2.0, q), angle, 16 * kEps + 1e-7 * angle);
        }
    }
    EXPECT_EQ(angleBetween(Quatd(0.5, 0.5, 0.5, 0.5), Quatd(0.5, 0.5, 0.5, 0.5)), 0.0);
}

TEST(Rotation, BadInputThrowsValueErrorWithExactMessages)
{
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    expectValueError([] { quatFromAxisAngle(Vec3d(0, 0, 0), 1.0); }, "quatFromAxisAngle: zero axis");
    expectValueError([] { quatFromAxisAngle(Vec3f(0, 0, 0), 1.0f); }, "quatFromAxisAngle: zero axis");
    expectValueError([&] { quatFromAxisAngle(Vec3d(nan, 0, 0), 1.0); }, "quatFromAxisAngle: non-finite axis [nan, 0, 0]");
    expectValueError([&] { quatFromAxisAngle(Vec3d(0, 1, 0), inf); }, "quatFromAxisAngle: non-finite angle inf");
    expectValueError([&] { quatFromEuler(Vec3d(0, nan, 0), EulerOrder::XYZ, EulerFrame::Intrinsic); },
                     "quatFromEuler: non-finite angles [0, nan, 0]");
    Mat3d m;
    m(1, 2) = nan;
    expectValueError([&] { quatFromMatrix(m); }, "quatFromMatrix: non-finite matrix");
    expectValueError([] { quatFromMatrix(Mat3d{{{1, 0, 0}, {0, 1, 0}, {0, 0, -1}}}); },
                     "quatFromMatrix: not a rotation matrix (|MᵀM − I| = 0, det = -1)");
    expectValueError([] { quatFromMatrix(Mat3d{{{2, 0, 0}, {0, 2, 0}, {0, 0, 2}}}); },
                     "quatFromMatrix: not a rotation matrix (|MᵀM − I| = 3, det = 8)");
    const Quatd zero = Quatd::zero(), bad(0, inf, 0, 0);
    expectValueError([&] { toMatrix3(zero); }, "toMatrix3: zero quaternion");
    expectValueError([&] { toMatrix4(zero); }, "toMatrix4: zero quaternion");
    expectValueError([&] { toMatrix3(bad); }, "toMatrix3: non-finite quaternion (0, inf, 0, 0)");
    expectValueError([&] { toAxisAngle(zero); }, "toAxisAngle: zero quaternion");
    expectValueError([&] { toEuler(zero, EulerOrder::ZYX, EulerFrame::Extrinsic); }, "toEuler: zero quaternion");
    expectValueError([&] { toEuler(bad, EulerOrder::ZYX, EulerFrame::Extrinsic); },
                     "toEuler: non-finite quaternion (0, inf, 0, 0)");
    expectValueError([&] { angleBetween(Quatd(), zero); }, "angleBetween: zero quaternion");
    expectValueError([] { parseEulerOrder("XYZ"); },
                     "unknown Euler order 'XYZ' (expected one of xyz, xzy, yxz, yzx, zxy, zyx, "
                     "xyx, xzx, yxy, yzy, zxz, zyz)");
    expectValueError([] { parseEulerOrder("xxy"); },
                     "unknown Euler order 'xxy' (expected one of xyz, xzy, yxz, yzx, zxy, zyx, "
                     "xyx, xzx, yxy, yzy, zxz, zyz)");
    expectValueError([] { parseEulerFrame("rotating"); },
                     "unknown Euler frame 'rotating' (expected intrinsic or extrinsic)");
}
