/// \file interpolation.cpp
/// nlerp, slerp, SQUAD and the C¹ orientation spline; float and double instantiations
/// at the end.

#include "core/interpolation.h"

#include "util/error.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace hamilton {

namespace {

template <typename T>
constexpr T unitTolerance() { return T(sizeof(T) == 4 ? 1e-3 : 1e-6); }

template <typename T>
void requireFinite(const char* op, const Quat<T>& q)
{
    if (!q.isFinite()) detail::throwNonFiniteQuat(op, q);
}

template <typename T>
void requireUnit(const char* op, const Quat<T>& q)
{
    requireFinite(op, q);
    const T n = norm(q);
    if (!(std::abs(n - T(1)) <= unitTolerance<T>())) {
        std::ostringstream os;
        os << op << ": not a unit quaternion " << q << " (|q| = " << n << ')';
        throw ValueError(os.str());
    }
}

template <typename T>
void requireFiniteParameter(const char* op, T t)
{
    if (!std::isfinite(t)) {
        std::ostringstream os;
        os << op << ": non-finite parameter " << t;
        throw ValueError(os.str());
    }
}

/// Slerp of unit a and b along the great circle through them (no sign flip, no
/// checks). θ is the 4D angle between a and b, from atan2 so it is accurate near 0;
/// the weights sin((1−t)θ)/sin θ and sin(tθ)/sin θ go through sinc so they are 1 − t
/// and t in the limit θ → 0. At t = 0 the weights are exactly (1, 0), at t = 1 (0, 1).
template <typename T>
Quat<T> slerpArc(const Quat<T>& a, const Quat<T>& b, T t)
{
    const T theta = T(2) * std::atan2(norm(a - b), norm(a + b));
    const T s = detail::sinc(theta);
    const T w0 = (T(1) - t) * detail::sinc((T(1) - t) * theta) / s;
    const T w1 = t * detail::sinc(t * theta) / s;
    return a * w0 + b * w1;
}

/// The pure-quaternion logarithm of a unit q, as a vector (rotation angle / 2 times axis).
template <typename T>
Vec3<T> logUnit(const Quat<T>& q)
{
    return quatLog(q).vec();
}

/// exp of the pure quaternion v.
template <typename T>
Quat<T> expPure(const Vec3<T>& v)
{
    return quatExp(Quat<T>::pure(v));
}

} // namespace

template <typename T>
Quat<T> nlerp(const Quat<T>& a, const Quat<T>& b, T t)
{
    requireFinite("nlerp", a);
    requireFinite("nlerp", b);
    requireFiniteParameter("nlerp", t);
    const Quat<T> bb = dot(a, b) < 0 ? -b : b;
    const Quat<T> r = a + (bb - a) * t;
    if (r.isZero()) detail::throwZeroQuat("nlerp");
    return r / norm(r);
}

template <typename T>
Quat<T> slerp(const Quat<T>& a, const Quat<T>& b, T t)
{
    requireUnit("slerp", a);
    requireUnit("slerp", b);
    requireFiniteParameter("slerp", t);
    return slerpArc(a, dot(a, b) < 0 ? -b : b, t);
}

template <typename T>
Quat<T> squad(const Quat<T>& q0, const Quat<T>& s0, const Quat<T>& s1, const Quat<T>& q1, T t)
{
    requireUnit("squad", q0);
    requireUnit("squad", s0);
    requireUnit("squad", s1);
    requireUnit("squad", q1);
    requireFiniteParameter("squad", t);
    const Quat<T> outer = slerp(q0, q1, t);
    const Quat<T> inner = slerp(s0, s1, t);
    return slerp(outer, inner, T(2) * t * (T(1) - t));
}

// ---------------------------------------------------------------------------------

template <typename T>
OrientationSpline<T>::OrientationSpline(std::vector<OrientationKey<T>> keys)
    : mKeys(std::move(keys))
{
    if (mKeys.empty()) throw ValueError("OrientationSpline: no keys");
    const size_t n = mKeys.size();
    for (size_t k = 0; k < n; ++k) {
        OrientationKey<T>& key = mKeys[k];
        std::ostringstream os;
        os << "OrientationSpline: ";
        if (!std::isfinite(key.time)) {
            os << "non-finite time " << key.time << " at key " << k;
            throw ValueError(os.str());
        }
        if (k > 0 && !(key.time > mKeys[k - 1].time)) {
            os << "key times must increase strictly, key " << k << " at " << key.time
               << " after " << mKeys[k - 1].time;
            throw ValueError(os.str());
        }
        if (!key.orientation.isFinite()) {
            os << "non-finite quaternion " << key.orientation << " at key " << k;
            throw ValueError(os.str());
        }
        if (key.orientation.isZero()) {
            os << "zero quaternion at key " << k;
            throw ValueError(os.str());
        }
        key.orientation = key.orientation / norm(key.orientation);
        if (k > 0 && dot(mKeys[k - 1].orientation, key.orientation) < 0) {
            key.orientation = -key.orientation;
        }
    }

    // Body-frame tangents ω_i (dq/dt = q ω_i), from the chords log(q_i* q_{i+1}) / h_i.
    std::vector<Vec3<T>> chord(n > 1 ? n - 1 : 0);
    for (size_t k = 0; k + 1 < n; ++k) {
        const T h = mKeys[k + 1].time - mKeys[k].time;
        chord[k] = logUnit(conjugate(mKeys[k].orientation) * mKeys[k + 1].orientation) / h;
    }
    mOut.assign(n, Quat<T>());
    mIn.assign(n, Quat<T>());
    for (size_t k = 0; k < n; ++k) {
        const Quat<T>& q = mKeys[k].orientation;
        if (n == 1) {
            mOut[k] = mIn[k] = q;
            break;
        }
        Vec3<T> omega;
        if (k == 0) {
            omega = chord[0];
        } else if (k + 1 == n) {
            omega = chord[n - 2];
        } else {
            const T h0 = mKeys[k].time - mKeys[k - 1].time;
            const T h1 = mKeys[k + 1].time - mKeys[k].time;
            omega = (chord[k - 1] * h1 + chord[k] * h0) / (h0 + h1);
        }
        if (k + 1 < n) {
            const T h1 = mKeys[k + 1].time - mKeys[k].time;
            mOut[k] = q * expPure(omega * (h1 / T(3)));
        }
        if (k > 0) {
            const T h0 = mKeys[k].time - mKeys[k - 1].time;
            mIn[k] = q * expPure(omega * (-h0 / T(3)));
        }
    }
}

template <typename T>
Quat<T> OrientationSpline<T>::evaluate(T time) const
{
    requireFiniteParameter("OrientationSpline::evaluate", time);
    if (mKeys.size() == 1 || time <= mKeys.front().time) return mKeys.front().orientation;
    if (time >= mKeys.back().time) return mKeys.back().orientation;
    // The segment [t_k, t_{k+1}) that holds `time`.
    const auto it = std::upper_bound(mKeys.begin(), mKeys.end(), time,
                                     [](T t, const OrientationKey<T>& key) { return t < key.time; });
    const size_t k = size_t(it - mKeys.begin()) - 1;
    const T u = (time - mKeys[k].time) / (mKeys[k + 1].time - mKeys[k].time);
    // De Casteljau with slerp on q_k, a_k, b_{k+1}, q_{k+1}.
    const Quat<T> p01 = slerpArc(mKeys[k].orientation, mOut[k], u);
    const Quat<T> p12 = slerpArc(mOut[k], mIn[k + 1], u);
    const Quat<T> p23 = slerpArc(mIn[k + 1], mKeys[k + 1].orientation, u);
    const Quat<T> p012 = slerpArc(p01, p12, u);
    const Quat<T> p123 = slerpArc(p12, p23, u);
    return slerpArc(p012, p123, u);
}

// ---------------------------------------------------------------------------------

#define HAMILTON_INSTANTIATE_INTERPOLATION(T)                                              \
    template Quat<T> nlerp(const Quat<T>&, const Quat<T>&, T);                             \
    template Quat<T> slerp(const Quat<T>&, const Quat<T>&, T);                             \
    template Quat<T> squad(const Quat<T>&, const Quat<T>&, const Quat<T>&, const Quat<T>&, T); \
    template class OrientationSpline<T>;

HAMILTON_INSTANTIATE_INTERPOLATION(float)
HAMILTON_INSTANTIATE_INTERPOLATION(double)

#undef HAMILTON_INSTANTIATE_INTERPOLATION

} // namespace hamilton
