#pragma once
/// \file quat.h
/// Quaternions w + x i + y j + z k (real part first), with Hamilton's product:
/// i² = j² = k² = ijk = −1, ij = k = −ji, jk = i = −kj, ki = j = −ik.
/// Small hot algebra lives here, inline; rotations, Euler angles and
/// interpolation live in rotation.h and interpolation.h.
///
/// Bad input. The functions that cannot give a finite answer throw
/// hamilton::ValueError with one of these messages (OP is the function's name,
/// Q the argument as operator<< prints it):
///     "OP: zero quaternion"                 inverse, normalize, quatLog, divLeft, divRight
///     "OP: non-finite quaternion Q"         inverse, normalize, quatExp, quatLog, quatPow
///     "OP: result overflows for Q"          inverse of a tiny q, quatExp of a large w
///     "quatPow: zero quaternion to the power P" for P <= 0; "quatPow: non-finite power P"
/// The plain operators (+, −, *, /) never check: they are the hot path.

#include "core/vec3.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>

namespace hamilton {

template <typename T>
struct Quat {
    T w = 1, x = 0, y = 0, z = 0;

    /// The identity rotation 1.
    constexpr Quat() = default;
    /// w + x i + y j + z k.
    constexpr Quat(T w_, T x_, T y_, T z_) : w(w_), x(x_), y(y_), z(z_) {}
    /// A real quaternion s + 0i + 0j + 0k.
    constexpr explicit Quat(T s) : w(s), x(0), y(0), z(0) {}
    /// Real part s, vector part v.
    constexpr Quat(T s, const Vec3<T>& v) : w(s), x(v.x), y(v.y), z(v.z) {}
    /// Converts the precision of each component.
    template <typename U>
    constexpr explicit Quat(const Quat<U>& q) : w(T(q.w)), x(T(q.x)), y(T(q.y)), z(T(q.z)) {}

    /// The pure quaternion 0 + v.
    static constexpr Quat pure(const Vec3<T>& v) { return {T(0), v.x, v.y, v.z}; }
    /// The multiplicative identity 1 (the identity rotation).
    static constexpr Quat identity() { return {}; }
    /// The additive identity 0.
    static constexpr Quat zero() { return {T(0), T(0), T(0), T(0)}; }

    /// The real (scalar) part w.
    constexpr T real() const { return w; }
    /// The vector (imaginary) part (x, y, z).
    constexpr Vec3<T> vec() const { return {x, y, z}; }
    /// Component i in the order w, x, y, z.
    constexpr T operator[](int i) const { return i == 0 ? w : (i == 1 ? x : (i == 2 ? y : z)); }

    /// Exact component-wise equality (q and −q differ here, though they rotate alike).
    constexpr bool operator==(const Quat& b) const { return w == b.w && x == b.x && y == b.y && z == b.z; }
    /// Exact component-wise inequality.
    constexpr bool operator!=(const Quat& b) const { return !(*this == b); }
    /// True when all four components are (positive or negative) zero.
    constexpr bool isZero() const { return w == 0 && x == 0 && y == 0 && z == 0; }
    /// True when no component is infinite or NaN.
    bool isFinite() const
    {
        return std::isfinite(w) && std::isfinite(x) && std::isfinite(y) && std::isfinite(z);
    }

    /// Component-wise sum.
    constexpr Quat operator+(const Quat& b) const { return {w + b.w, x + b.x, y + b.y, z + b.z}; }
    /// Component-wise difference.
    constexpr Quat operator-(const Quat& b) const { return {w - b.w, x - b.x, y - b.y, z - b.z}; }
    /// Negation (the same rotation as q).
    constexpr Quat operator-() const { return {-w, -x, -y, -z}; }
    /// Scalar multiple.
    constexpr Quat operator*(T s) const { return {w * s, x * s, y * s, z * s}; }
    /// Scalar quotient; no check for s = 0.
    constexpr Quat operator/(T s) const { return {w / s, x / s, y / s, z / s}; }

    /// Hamilton product; it does not commute.
    constexpr Quat operator*(const Quat& b) const
    {
        return {w * b.w - x * b.x - y * b.y - z * b.z,
                w * b.x + x * b.w + y * b.z - z * b.y,
                w * b.y - x * b.z + y * b.w + z * b.x,
                w * b.z + x * b.y - y * b.x + z * b.w};
    }
    /// In-place forms of the operators above.
    constexpr Quat& operator+=(const Quat& b) { return *this = *this + b; }
    constexpr Quat& operator-=(const Quat& b) { return *this = *this - b; }
    constexpr Quat& operator*=(const Quat& b) { return *this = *this * b; }
    constexpr Quat& operator*=(T s) { return *this = *this * s; }
    constexpr Quat& operator/=(T s) { return *this = *this / s; }
};

/// Scalar multiple s q (scalars commute with quaternions).
template <typename T>
constexpr Quat<T> operator*(T s, const Quat<T>& q) { return q * s; }

/// q* = w − x i − y j − z k.
template <typename T>
constexpr Quat<T> conjugate(const Quat<T>& q) { return {q.w, -q.x, -q.y, -q.z}; }
/// |q|² = w² + x² + y² + z².
template <typename T>
constexpr T normSquared(const Quat<T>& q) { return q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z; }
/// |q|, computed without overflow or underflow for any finite q.
template <typename T>
T norm(const Quat<T>& q) { return std::hypot(std::hypot(q.w, q.x), std::hypot(q.y, q.z)); }
/// Four-dimensional dot product.
template <typename T>
constexpr T dot(const Quat<T>& a, const Quat<T>& b) { return a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z; }

namespace detail {
/// Throws ValueError("OP: zero quaternion").
[[noreturn]] void throwZeroQuat(const char* op);
/// Throws ValueError("OP: non-finite quaternion Q").
template <typename T>
[[noreturn]] void throwNonFiniteQuat(const char* op, const Quat<T>& q);
/// Throws ValueError("OP: result overflows for Q").
template <typename T>
[[noreturn]] void throwOverflowQuat(const char* op, const Quat<T>& q);
/// Throws ValueError("quatPow: non-finite power P") when P is not finite, else
/// ValueError("quatPow: zero quaternion to the power P").
template <typename T>
[[noreturn]] void throwBadPow(T p);

/// π in the precision T.
template <typename T>
constexpr T pi() { return T(3.141592653589793238462643383279502884L); }

/// Throws unless q is finite and non-zero (the precondition of inverse and normalize).
template <typename T>
inline void requireFiniteNonZero(const char* op, const Quat<T>& q)
{
    if (!q.isFinite()) throwNonFiniteQuat(op, q);
    if (q.isZero()) throwZeroQuat(op);
}

/// sin(x)/x, accurate near 0 (Taylor series below the fourth root of epsilon).
template <typename T>
inline T sinc(T x)
{
    const T ax = std::abs(x);
    if (ax < T(2) * std::sqrt(std::sqrt(std::numeric_limits<T>::epsilon()))) {
        return T(1) - x * x / T(6);
    }
    return std::sin(x) / x;
}
} // namespace detail

/// q⁻¹ = q* / |q|², so q q⁻¹ = q⁻¹ q = 1. Scaled by the largest component first, so
/// it neither underflows nor overflows for any finite q whose inverse is finite.
/// Throws ValueError ("inverse: zero quaternion", "inverse: non-finite quaternion Q",
/// "inverse: result overflows for Q").
template <typename T>
Quat<T> inverse(const Quat<T>& q)
{
    detail::requireFiniteNonZero("inverse", q);
    const T s = std::max(std::max(std::abs(q.w), std::abs(q.x)), std::max(std::abs(q.y), std::abs(q.z)));
    const Quat<T> u = q / s;                        // largest component ±1: no under/overflow
    const Quat<T> r = conjugate(u) / (normSquared(u) * s);
    if (!r.isFinite()) detail::throwOverflowQuat("inverse", q);
    return r;
}

/// Right division a b⁻¹ (the quotient "a over b" of Imath and Shoemake).
/// Throws as inverse(b), with OP "divRight".
template <typename T>
Quat<T> divRight(const Quat<T>& a, const Quat<T>& b)
{
    detail::requireFiniteNonZero("divRight", b);
    return a * inverse(b);
}

/// Left division b⁻¹ a. Throws as inverse(b), with OP "divLeft".
template <typename T>
Quat<T> divLeft(const Quat<T>& a, const Quat<T>& b)
{
    detail::requireFiniteNonZero("divLeft", b);
    return inverse(b) * a;
}

/// q / |q|, a unit quaternion. Throws ValueError ("normalize: zero quaternion",
/// "normalize: non-finite quaternion Q"). Exact for subnormal q (norm uses hypot).
template <typename T>
Quat<T> normalize(const Quat<T>& q)
{
    detail::requireFiniteNonZero("normalize", q);
    return q / norm(q);
}

/// True when | |q| − 1 | <= tolerance.
template <typename T>
bool isUnit(const Quat<T>& q, T tolerance = std::sqrt(std::numeric_limits<T>::epsilon()))
{
    return std::abs(norm(q) - T(1)) <= tolerance;
}

/// The exponential e^q = e^w (cos|v| + sin|v| v/|v|) with v = vec(q); e^0 = 1.
/// exp of a pure quaternion θ/2 u (unit u) is the rotation by θ about u.
/// Throws ValueError ("quatExp: non-finite quaternion Q", "quatExp: result overflows for Q").
template <typename T>
Quat<T> quatExp(const Quat<T>& q)
{
    if (!q.isFinite()) detail::throwNonFiniteQuat("quatExp", q);
    const Vec3<T> v = q.vec();
    const T a = length(v);
    const T ew = std::exp(q.w);
    const Quat<T> r(ew * std::cos(a), v * (ew * detail::sinc(a)));
    if (!r.isFinite()) detail::throwOverflowQuat("quatExp", q);
    return r;
}

/// The principal logarithm ln|q| + acos(w/|q|) v/|v|, with imaginary part of
/// length in [0, π]; quatExp(quatLog(q)) = q. For a negative real q the axis is
/// ambiguous; i is chosen (ln|w| + π i). Throws ValueError ("quatLog: zero quaternion",
/// "quatLog: non-finite quaternion Q").
template <typename T>
Quat<T> quatLog(const Quat<T>& q)
{
    detail::requireFiniteNonZero("quatLog", q);
    const Vec3<T> v = q.vec();
    const T vn = length(v);
    const T qn = norm(q);
    const T angle = std::atan2(vn, q.w);            // in [0, π], accurate at every angle
    if (vn == T(0)) {
        return q.w > 0 ? Quat<T>(std::log(qn)) : Quat<T>(std::log(qn), detail::pi<T>(), T(0), T(0));
    }
    return Quat<T>(std::log(qn), v * (angle / vn));
}

/// q^p = exp(p ln q) for real p (the principal power). For a unit q this is the
/// rotation of q scaled to p times its angle. 0^p = 0 for p > 0.
/// Throws ValueError ("quatPow: non-finite quaternion Q", "quatPow: zero quaternion
/// to the power P" for p <= 0, and for a non-finite p "quatPow: non-finite power P").
template <typename T>
Quat<T> quatPow(const Quat<T>& q, T p)
{
    if (!q.isFinite()) detail::throwNonFiniteQuat("quatPow", q);
    if (!std::isfinite(p)) detail::throwBadPow(p);
    if (q.isZero()) {
        if (p > 0) return Quat<T>::zero();
        detail::throwBadPow(p);
    }
    return quatExp(quatLog(q) * p);
}

/// v' = q v q* for a unit quaternion q, in the expanded form
/// v' = v + 2w (u × v) + 2 u × (u × v) with u = vec(q) (15 multiplies, 15 adds).
template <typename T>
constexpr Vec3<T> rotate(const Quat<T>& q, const Vec3<T>& v)
{
    const Vec3<T> u = q.vec();
    const Vec3<T> t = cross(u, v) * T(2);
    return v + t * q.w + cross(u, t);
}

/// Prints "(w, x, y, z)".
template <typename T>
std::ostream& operator<<(std::ostream& os, const Quat<T>& q)
{
    return os << '(' << q.w << ", " << q.x << ", " << q.y << ", " << q.z << ')';
}

using Quatf = Quat<float>;
using Quatd = Quat<double>;

} // namespace hamilton
