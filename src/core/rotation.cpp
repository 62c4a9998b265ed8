/// \file rotation.cpp
/// Conversions between quaternions, matrices, axis–angle and Euler angles.
/// Instantiated for float and double at the end of the file.

#include "core/rotation.h"

#include "util/error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace hamilton {

namespace {

/// The rows of a square matrix, "[[a, b], [c, d]]".
template <typename T, int N>
std::ostream& printRows(std::ostream& os, const T (&m)[N][N])
{
    os << '[';
    for (int i = 0; i < N; ++i) {
        os << (i ? ", [" : "[");
        for (int j = 0; j < N; ++j) os << (j ? ", " : "") << m[i][j];
        os << ']';
    }
    return os << ']';
}

/// q / |q| after the finite, non-zero check that names `op` in its message.
template <typename T>
Quat<T> unitOf(const char* op, const Quat<T>& q)
{
    detail::requireFiniteNonZero(op, q);
    return q / norm(q);
}

/// The rotation by `angle` about coordinate axis `axis` (0 = x, 1 = y, 2 = z).
template <typename T>
Quat<T> axisRotation(int axis, T angle)
{
    const T h = angle / T(2);
    Quat<T> q(std::cos(h), T(0), T(0), T(0));
    const T s = std::sin(h);
    if (axis == 0) q.x = s;
    else if (axis == 1) q.y = s;
    else q.z = s;
    return q;
}

/// An angle in (−2π, 2π] brought into [−π, π].
template <typename T>
T wrapAngle(T a)
{
    const T pi = detail::pi<T>();
    if (a > pi) return a - T(2) * pi;
    if (a < -pi) return a + T(2) * pi;
    return a;
}

/// The extrinsic Euler angles (about fixed axes i, then j, then k; q = q_k q_j q_i) of
/// q, by Bernardes & Viollet (2022), Algorithm 1. For a proper order k == i.
///
/// Derivation for a proper order: with ε the sign of the permutation (i, j, m), m the
/// remaining axis, q_i(γ) q_j(β) q_i(α) has components
///     w = cos(β/2) cos((α+γ)/2),  q_i = cos(β/2) sin((α+γ)/2),
///     q_j = sin(β/2) cos((α−γ)/2), ε q_m = sin(β/2) sin((γ−α)/2),
/// so β = 2 atan2(|(q_j, ε q_m)|, |(w, q_i)|) and the half sum and half difference of
/// α, γ are two more atan2. A Tait–Bryan order is reduced to the proper order (i, j, i)
/// by a rotation of π/2 about j, which mixes the components as below; β then shifts by
/// −π/2 and γ takes the sign ε.
///
/// At gimbal lock (β = 0 or π; a tolerance of a few ulps on the ratio of the two
/// hypotenuses) only α + γ or α − γ is defined: `zeroFirst` picks which angle is set
/// to 0 (the caller's third angle, which is α when the caller's order is intrinsic).
template <typename T>
Vec3<T> extrinsicEuler(const Quat<T>& q, int i, int j, int k, bool zeroFirst)
{
    const bool proper = i == k;
    const int m = proper ? 3 - i - j : k;
    const T sign = T((i - j) * (j - m) * (m - i) / 2);
    const T v[3] = {q.x, q.y, q.z};
    T a, b, c, d;
    if (proper) {
        a = q.w;
        b = v[i];
        c = v[j];
        d = v[m] * sign;
    } else {
        a = q.w - v[j];
        b = v[i] + v[m] * sign;
        c = v[j] + q.w;
        d = v[m] * sign - v[i];
    }
    const T hab = std::hypot(a, b), hcd = std::hypot(c, d);
    T beta = T(2) * std::atan2(hcd, hab);
    const T halfSum = std::atan2(b, a);
    const T halfDiff = std::atan2(d, c); // (γ − α)/2
    const T lockTol = T(8) * std::numeric_limits<T>::epsilon();
    T alpha, gamma;
    if (hcd <= lockTol * hab) { // β = 0: only α + γ = 2 halfSum
        alpha = zeroFirst ? T(0) : T(2) * halfSum;
        gamma = zeroFirst ? T(2) * halfSum : T(0);
    } else if (hab <= lockTol * hcd) { // β = π: only γ − α = 2 halfDiff
        alpha = zeroFirst ? T(0) : T(-2) * halfDiff;
        gamma = zeroFirst ? T(2) * halfDiff : T(0);
    } else {
        alpha = halfSum - halfDiff;
        gamma = halfSum + halfDiff;
    }
    if (!proper) {
        gamma *= sign;
        beta -= detail::pi<T>() / T(2);
    }
    return {wrapAngle(alpha), beta, wrapAngle(gamma)};
}

} // namespace

template <typename T>
std::ostream& operator<<(std::ostream& os, const Mat3<T>& m)
{
    return printRows(os, m.m);
}

template <typename T>
std::ostream& operator<<(std::ostream& os, const Mat4<T>& m)
{
    return printRows(os, m.m);
}

template <typename T>
std::ostream& operator<<(std::ostream& os, const AxisAngle<T>& a)
{
    return os << "AxisAngle(" << a.axis << ", " << a.angle << ')';
}

// ---------------------------------------------------------------------------------

template <typename T>
Mat3<T> toMatrix3(const Quat<T>& q)
{
    const Quat<T> u = unitOf("toMatrix3", q);
    const T xx = u.x * u.x, yy = u.y * u.y, zz = u.z * u.z;
    const T xy = u.x * u.y, xz = u.x * u.z, yz = u.y * u.z;
    const T wx = u.w * u.x, wy = u.w * u.y, wz = u.w * u.z;
    Mat3<T> r;
    r.m[0][0] = T(1) - T(2) * (yy + zz);
    r.m[0][1] = T(2) * (xy - wz);
    r.m[0][2] = T(2) * (xz + wy);
    r.m[1][0] = T(2) * (xy + wz);
    r.m[1][1] = T(1) - T(2) * (xx + zz);
    r.m[1][2] = T(2) * (yz - wx);
    r.m[2][0] = T(2) * (xz - wy);
    r.m[2][1] = T(2) * (yz + wx);
    r.m[2][2] = T(1) - T(2) * (xx + yy);
    return r;
}

template <typename T>
Mat4<T> toMatrix4(const Quat<T>& q)
{
    detail::requireFiniteNonZero("toMatrix4", q);
    const Mat3<T> r = toMatrix3(q);
    Mat4<T> m;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) m.m[i][j] = r.m[i][j];
    }
    return m;
}

template <typename T>
Quat<T> quatFromMatrix(const Mat3<T>& m, T tolerance)
{
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            if (!std::isfinite(m.m[i][j])) throw ValueError("quatFromMatrix: non-finite matrix");
        }
    }
    const Mat3<T> g = m.transposed() * m;
    T err = 0;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) err = std::max(err, std::abs(g.m[i][j] - T(i == j)));
    }
    const T det = m.determinant();
    if (!(err <= tolerance) || !(det > 0)) {
        std::ostringstream os;
        os << "quatFromMatrix: not a rotation matrix (|MᵀM − I| = " << err << ", det = " << det << ')';
        throw ValueError(os.str());
    }
    // Shepperd (1978): pick the largest of 4w², 4x², 4y², 4z², i.e. of trace, m00, m11,
    // m22; its root is at least 1/2 so the other three components divide by >= 1/2.
    const T t = m.m[0][0] + m.m[1][1] + m.m[2][2];
    Quat<T> q;
    if (t >= m.m[0][0] && t >= m.m[1][1] && t >= m.m[2][2]) {
        const T r = std::sqrt(T(1) + t), s = T(0.5) / r;
        q = {T(0.5) * r, (m.m[2][1] - m.m[1][2]) * s, (m.m[0][2] - m.m[2][0]) * s,
             (m.m[1][0] - m.m[0][1]) * s};
    } else if (m.m[0][0] >= m.m[1][1] && m.m[0][0] >= m.m[2][2]) {
        const T r = std::sqrt(T(1) + m.m[0][0] - m.m[1][1] - m.m[2][2]), s = T(0.5) / r;
        q = {(m.m[2][1] - m.m[1][2]) * s, T(0.5) * r, (m.m[0][1] + m.m[1][0]) * s,
             (m.m[0][2] + m.m[2][0]) * s};
    } else if (m.m[1][1] >= m.m[2][2]) {
        const T r = std::sqrt(T(1) - m.m[0][0] + m.m[1][1] - m.m[2][2]), s = T(0.5) / r;
        q = {(m.m[0][2] - m.m[2][0]) * s, (m.m[0][1] + m.m[1][0]) * s, T(0.5) * r,
             (m.m[1][2] + m.m[2][1]) * s};
    } else {
        const T r = std::sqrt(T(1) - m.m[0][0] - m.m[1][1] + m.m[2][2]), s = T(0.5) / r;
        q = {(m.m[1][0] - m.m[0][1]) * s, (m.m[0][2] + m.m[2][0]) * s,
             (m.m[1][2] + m.m[2][1]) * s, T(0.5) * r};
    }
    if (q.w < 0) q = -q;
    return q / norm(q); // exact unit length even for a slightly non-orthogonal M
}

// ---------------------------------------------------------------------------------

template <typename T>
Quat<T> quatFromAxisAngle(const Vec3<T>& axis, T angle)
{
    if (!axis.isFinite()) {
        std::ostringstream os;
        os << "quatFromAxisAngle: non-finite axis " << axis;
        throw ValueError(os.str());
    }
    if (!std::isfinite(angle)) {
        std::ostringstream os;
        os << "quatFromAxisAngle: non-finite angle " << angle;
        throw ValueError(os.str());
    }
    const T len = std::hypot(axis.x, axis.y, axis.z);
    if (len == T(0)) throw ValueError("quatFromAxisAngle: zero axis");
    const T h = angle / T(2);
    return Quat<T>(std::cos(h), axis * (std::sin(h) / len));
}

template <typename T>
AxisAngle<T> toAxisAngle(const Quat<T>& q)
{
    Quat<T> u = unitOf("toAxisAngle", q);
    if (u.w < 0) u = -u;
    const Vec3<T> v = u.vec();
    const T vn = std::hypot(v.x, v.y, v.z);
    AxisAngle<T> r;
    r.angle = T(2) * std::atan2(vn, u.w);
    if (vn > 0) r.axis = v / vn;
    return r;
}

// ---------------------------------------------------------------------------------

const char* eulerOrderName(EulerOrder order)
{
    for (const auto& e : kEulerOrderNames) {
        if (e.order == order) return e.name;
    }
    return "?";
}

EulerOrder parseEulerOrder(std::string_view name)
{
    for (const auto& e : kEulerOrderNames) {
        if (name == e.name) return e.order;
    }
    std::string msg = "unknown Euler order '" + std::string(name) + "' (expected one of ";
    for (size_t i = 0; i < kEulerOrderNames.size(); ++i) {
        msg += (i ? ", " : "");
        msg += kEulerOrderNames[i].name;
    }
    throw ValueError(msg + ")");
}

const char* eulerFrameName(EulerFrame frame)
{
    return frame == EulerFrame::Intrinsic ? "intrinsic" : "extrinsic";
}

EulerFrame parseEulerFrame(std::string_view name)
{
    if (name == "intrinsic") return EulerFrame::Intrinsic;
    if (name == "extrinsic") return EulerFrame::Extrinsic;
    throw ValueError("unknown Euler frame '" + std::string(name) +
                     "' (expected intrinsic or extrinsic)");
}

std::array<int, 3> eulerAxes(EulerOrder order)
{
    const char* n = eulerOrderName(order);
    return {n[0] - 'x', n[1] - 'x', n[2] - 'x'};
}

bool isProperEuler(EulerOrder order)
{
    const auto a = eulerAxes(order);
    return a[0] == a[2];
}

std::ostream& operator<<(std::ostream& os, EulerOrder order) { return os << eulerOrderName(order); }
std::ostream& operator<<(std::ostream& os, EulerFrame frame) { return os << eulerFrameName(frame); }

template <typename T>
Quat<T> quatFromEuler(const Vec3<T>& angles, EulerOrder order, EulerFrame frame)
{
    if (!angles.isFinite()) {
        std::ostringstream os;
        os << "quatFromEuler: non-finite angles " << angles;
        throw ValueError(os.str());
    }
    const auto ax = eulerAxes(order);
    const Quat<T> q0 = axisRotation(ax[0], angles.x);
    const Quat<T> q1 = axisRotation(ax[1], angles.y);
    const Quat<T> q2 = axisRotation(ax[2], angles.z);
    return frame == EulerFrame::Intrinsic ? q0 * q1 * q2 : q2 * q1 * q0;
}

template <typename T>
Vec3<T> toEuler(const Quat<T>& q, EulerOrder order, EulerFrame frame)
{
    detail::requireFiniteNonZero("toEuler", q); // the method is scale invariant
    const auto ax = eulerAxes(order);
    if (frame == EulerFrame::Extrinsic) return extrinsicEuler(q, ax[0], ax[1], ax[2], false);
    // Intrinsic (a0, a1, a2) about (i, j, k) is extrinsic (a2, a1, a0) about (k, j, i).
    const Vec3<T> e = extrinsicEuler(q, ax[2], ax[1], ax[0], true);
    return {e.z, e.y, e.x};
}

// ---------------------------------------------------------------------------------

template <typename T>
T angleBetween(const Quat<T>& a, const Quat<T>& b)
{
    const Quat<T> ua = unitOf("angleBetween", a);
    Quat<T> ub = unitOf("angleBetween", b);
    if (dot(ua, ub) < 0) ub = -ub;
    return T(4) * std::atan2(norm(ua - ub), norm(ua + ub));
}

// ---------------------------------------------------------------------------------

#define HAMILTON_INSTANTIATE_ROTATION(T)                                                  \
    template std::ostream& operator<<(std::ostream&, const Mat3<T>&);                     \
    template std::ostream& operator<<(std::ostream&, const Mat4<T>&);                     \
    template std::ostream& operator<<(std::ostream&, const AxisAngle<T>&);                \
    template Mat3<T> toMatrix3(const Quat<T>&);                                           \
    template Mat4<T> toMatrix4(const Quat<T>&);                                           \
    template Quat<T> quatFromMatrix(const Mat3<T>&, T);                                   \
    template Quat<T> quatFromAxisAngle(const Vec3<T>&, T);                                \
    template AxisAngle<T> toAxisAngle(const Quat<T>&);                                    \
    template Quat<T> quatFromEuler(const Vec3<T>&, EulerOrder, EulerFrame);               \
    template Vec3<T> toEuler(const Quat<T>&, EulerOrder, EulerFrame);                     \
    template T angleBetween(const Quat<T>&, const Quat<T>&);

HAMILTON_INSTANTIATE_ROTATION(float)
HAMILTON_INSTANTIATE_ROTATION(double)

#undef HAMILTON_INSTANTIATE_ROTATION

} // namespace hamilton
