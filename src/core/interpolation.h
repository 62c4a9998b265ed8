#pragma once
/// \file interpolation.h
/// Interpolating orientations (unit quaternions) and scalars: nlerp, SLERP along the
/// shortest arc, Shoemake's SQUAD step, and a C¹ spline through orientation keys at
/// non-uniform times, for animation tracks.
///
/// Bad input throws hamilton::ValueError with these exact messages:
///     "OP: non-finite quaternion Q"      OP = nlerp, slerp, squad
///     "OP: not a unit quaternion Q (|q| = N)"   slerp and squad, when | |q| − 1 | > tol
///                                        (tol: 1e-3 for float, 1e-6 for double)
///     "OP: non-finite parameter T"       nlerp, slerp, squad, OrientationSpline::evaluate
///     "nlerp: zero quaternion"           (nlerp normalises its result)
///     "OrientationSpline: no keys"
///     "OrientationSpline: non-finite time T at key K"   (K counts from 0)
///     "OrientationSpline: key times must increase strictly, key K at T after T0"
///     "OrientationSpline: zero quaternion at key K", "... non-finite quaternion Q at key K"

#include "core/quat.h"
#include "core/vec3.h"

#include <vector>

namespace hamilton {

/// a + t (b − a): the straight line, exact at t = 0 and t = 1.
template <typename T>
constexpr T lerp(T a, T b, T t) { return t == T(1) ? b : a + t * (b - a); }

/// The cubic Hermite curve on an interval of length h: value p0 with derivative m0 at
/// u = 0, p1 with m1 at u = 1, evaluated at u in [0, 1] (derivatives per unit of the
/// key parameter, hence the factor h).
template <typename T>
constexpr T hermite(T p0, T m0, T p1, T m1, T h, T u)
{
    const T u2 = u * u, u3 = u2 * u;
    return (T(2) * u3 - T(3) * u2 + T(1)) * p0 + (u3 - T(2) * u2 + u) * h * m0 +
           (T(3) * u2 - T(2) * u3) * p1 + (u3 - u2) * h * m1;
}

/// The derivative at the middle key of three (t0 < t1 < t2) that a non-uniform
/// Catmull-Rom (Bessel) spline uses: the slope at t1 of the parabola through the keys,
/// ((t2 − t1) s01 + (t1 − t0) s12) / (t2 − t0) with s01, s12 the chord slopes.
template <typename T>
constexpr T besselTangent(T t0, T p0, T t1, T p1, T t2, T p2)
{
    const T h0 = t1 - t0, h1 = t2 - t1;
    return (h1 * (p1 - p0) / h0 + h0 * (p2 - p1) / h1) / (h0 + h1);
}

/// Normalised linear interpolation along the shorter arc (b is negated when
/// dot(a, b) < 0): normalize(a + t (±b − a)). Cheap; not constant speed.
template <typename T>
Quat<T> nlerp(const Quat<T>& a, const Quat<T>& b, T t);

/// Spherical linear interpolation from unit a (t = 0) to unit b (t = 1) along the
/// shortest arc between the rotations: b is replaced by −b when dot(a, b) < 0, so at
/// t = 1 the result is b or −b (the same rotation). Constant angular speed; the
/// result is exactly a at t = 0 and exactly ±b at t = 1. Stable for nearly parallel
/// inputs: the arc angle is θ = 2 atan2(|a − b|, |a + b|) and the weights
/// sin((1 − t)θ)/sin θ, sin(tθ)/sin θ are computed through sinc, so they tend to
/// 1 − t and t as θ → 0 with no cancellation; opposite inputs (b ≈ −a) are the same
/// rotation and hence the nearly parallel case after the sign flip. t outside [0, 1]
/// extrapolates along the same great circle.
template <typename T>
Quat<T> slerp(const Quat<T>& a, const Quat<T>& b, T t);

/// Shoemake's SQUAD step: slerp(slerp(q0, q1, t), slerp(s0, s1, t), 2t(1 − t)) for
/// unit quaternions. (OrientationSpline uses the cubic Bézier form instead, which is C¹
/// for non-uniform key times.)
template <typename T>
Quat<T> squad(const Quat<T>& q0, const Quat<T>& s0, const Quat<T>& s1, const Quat<T>& q1, T t);

/// One key of an orientation track: an orientation at a time (frames, seconds: any unit).
template <typename T>
struct OrientationKey {
    T time = 0;
    Quat<T> orientation;
};

/// A C¹ spline through orientation keys at strictly increasing, non-uniform times.
///
/// Each segment [t_i, t_{i+1}] (length h_i) is Shoemake's (1985) spherical cubic Bézier
/// curve q_i, a_i, b_{i+1}, q_{i+1}, evaluated by De Casteljau's construction with slerp.
/// Its end derivatives are dq/dt = q_i ω_i at t_i with ω_i = 3 log(q_i* a_i) / h_i, and
/// q_{i+1} (3 log(b_{i+1}* q_{i+1}) / h_i) at t_{i+1} (the analogue of n(p1 − p0) for
/// Euclidean Bézier curves). Given a body-frame tangent ω_i per key we therefore set
///     a_i = q_i exp(ω_i h_i / 3),   b_i = q_i exp(−ω_i h_{i−1} / 3),
/// which makes both one-sided derivatives at an interior key equal q_i ω_i: the angular
/// velocity (2 ω_i in the body frame, radians per time unit) is continuous even for
/// uneven key spacing, where SQUAD with Shoemake's uniform tangents is not. The
/// tangent is the Bessel (non-uniform Catmull-Rom) average of the chords,
///     ω_i = (h_i log(q_{i−1}* q_i)/h_{i−1} + h_{i−1} log(q_i* q_{i+1})/h_i) / (h_{i−1} + h_i),
/// and the one-sided chord at the first and last key. The keys are first made
/// same-hemisphere (q_{i+1} negated when dot(q_i, q_{i+1}) < 0), so every segment turns
/// the short way; with two keys the spline is exactly slerp. Keys are normalised.
/// Outside [t_first, t_last] the spline holds the end orientation.
template <typename T>
class OrientationSpline {
public:
    /// Builds the spline; throws ValueError (messages in the file comment) for no keys,
    /// non-finite or non-increasing times, zero or non-finite orientations.
    explicit OrientationSpline(std::vector<OrientationKey<T>> keys);

    /// The orientation (unit quaternion) at `time`; exactly the key's orientation
    /// (as stored, possibly negated for hemisphere consistency) at a key time.
    Quat<T> evaluate(T time) const;

    /// The keys as stored: normalised and made same-hemisphere.
    const std::vector<OrientationKey<T>>& keys() const { return mKeys; }

private:
    std::vector<OrientationKey<T>> mKeys;
    std::vector<Quat<T>> mOut; ///< a_i: the Bézier control point after key i
    std::vector<Quat<T>> mIn;  ///< b_i: the Bézier control point before key i
};

} // namespace hamilton
