#pragma once
/// \file quat.h
/// Quaternions w + x i + y j + z k (real part first), with Hamilton's product:
/// i² = j² = k² = ijk = −1, ij = k = −ji, jk = i = −kj, ki = j = −ik.
/// Small hot algebra lives here, inline; rotations, Euler angles and
/// interpolation live in rotation.h and interpolation.h.

#include "core/vec3.h"

#include <cmath>
#include <ostream>

namespace hamilton {

template <typename T>
struct Quat {
    T w = 1, x = 0, y = 0, z = 0;

    /// The identity rotation 1.
    constexpr Quat() = default;
    constexpr Quat(T w_, T x_, T y_, T z_) : w(w_), x(x_), y(y_), z(z_) {}
    /// A real quaternion s + 0i + 0j + 0k.
    constexpr explicit Quat(T s) : w(s), x(0), y(0), z(0) {}
    /// Real part s, vector part v.
    constexpr Quat(T s, const Vec3<T>& v) : w(s), x(v.x), y(v.y), z(v.z) {}
    template <typename U>
    constexpr explicit Quat(const Quat<U>& q) : w(T(q.w)), x(T(q.x)), y(T(q.y)), z(T(q.z)) {}

    /// The pure quaternion 0 + v.
    static constexpr Quat pure(const Vec3<T>& v) { return {T(0), v.x, v.y, v.z}; }
    static constexpr Quat identity() { return {}; }
    static constexpr Quat zero() { return {T(0), T(0), T(0), T(0)}; }

    constexpr T real() const { return w; }
    constexpr Vec3<T> vec() const { return {x, y, z}; }
    constexpr T operator[](int i) const { return i == 0 ? w : (i == 1 ? x : (i == 2 ? y : z)); }

    constexpr bool operator==(const Quat& b) const { return w == b.w && x == b.x && y == b.y && z == b.z; }
    constexpr bool operator!=(const Quat& b) const { return !(*this == b); }
    constexpr bool isZero() const { return w == 0 && x == 0 && y == 0 && z == 0; }
    bool isFinite() const
    {
        return std::isfinite(w) && std::isfinite(x) && std::isfinite(y) && std::isfinite(z);
    }

    constexpr Quat operator+(const Quat& b) const { return {w + b.w, x + b.x, y + b.y, z + b.z}; }
    constexpr Quat operator-(const Quat& b) const { return {w - b.w, x - b.x, y - b.y, z - b.z}; }
    constexpr Quat operator-() const { return {-w, -x, -y, -z}; }
    constexpr Quat operator*(T s) const { return {w * s, x * s, y * s, z * s}; }
    constexpr Quat operator/(T s) const { return {w / s, x / s, y / s, z / s}; }

    /// Hamilton product; it does not commute.
    constexpr Quat operator*(const Quat& b) const
    {
        return {w * b.w - x * b.x - y * b.y - z * b.z,
                w * b.x + x * b.w + y * b.z - z * b.y,
                w * b.y - x * b.z + y * b.w + z * b.x,
                w * b.z + x * b.y - y * b.x + z * b.w};
    }
    constexpr Quat& operator+=(const Quat& b) { return *this = *this + b; }
    constexpr Quat& operator-=(const Quat& b) { return *this = *this - b; }
    constexpr Quat& operator*=(const Quat& b) { return *this = *this * b; }
    constexpr Quat& operator*=(T s) { return *this = *this * s; }
};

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

/// v' = q v q* for a unit quaternion q, in the expanded form
/// v' = v + 2w (u × v) + 2 u × (u × v) with u = vec(q) (15 multiplies, 15 adds).
template <typename T>
constexpr Vec3<T> rotate(const Quat<T>& q, const Vec3<T>& v)
{
    const Vec3<T> u = q.vec();
    const Vec3<T> t = cross(u, v) * T(2);
    return v + t * q.w + cross(u, t);
}

template <typename T>
std::ostream& operator<<(std::ostream& os, const Quat<T>& q)
{
    return os << '(' << q.w << ", " << q.x << ", " << q.y << ", " << q.z << ')';
}

using Quatf = Quat<float>;
using Quatd = Quat<double>;

} // namespace hamilton
