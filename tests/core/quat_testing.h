#pragma once
/// \file quat_testing.h
/// Helpers shared by the quaternion, rotation and interpolation tests, and the
/// NaN-propagating max and min that every test's worst-error accumulator uses.

#include "util/error.h"
#include "core/quat.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>

namespace hamilton::testing {

/// Runs f and expects a ValueError whose what() is exactly `message`.
inline void expectValueError(const std::function<void()>& f, const std::string& message)
{
    try {
        f();
        ADD_FAILURE() << "no exception, expected: " << message;
    } catch (const ValueError& e) {
        EXPECT_EQ(std::string(e.what()), message);
    } catch (const std::exception& e) {
        ADD_FAILURE() << "wrong exception type: " << e.what();
    }
}

/// The larger of a and b, or NaN when either is NaN. std::max(worst, NaN) returns
/// worst, so a worst-error accumulator built on it lets a NaN error pass any bound;
/// with nanMax the NaN reaches the final EXPECT_LT, which then fails.
template <typename T>
T nanMax(T a, T b)
{
    return std::isnan(a) || std::isnan(b) ? std::numeric_limits<T>::quiet_NaN() : std::max(a, b);
}

/// The smaller of a and b, or NaN when either is NaN (see nanMax).
template <typename T>
T nanMin(T a, T b)
{
    return std::isnan(a) || std::isnan(b) ? std::numeric_limits<T>::quiet_NaN() : std::min(a, b);
}

/// The largest component-wise difference of two quaternions (NaN if any is NaN).
template <typename T>
T maxAbsDiff(const Quat<T>& a, const Quat<T>& b)
{
    return nanMax(nanMax(std::abs(a.w - b.w), std::abs(a.x - b.x)), nanMax(std::abs(a.y - b.y), std::abs(a.z - b.z)));
}

/// The largest component-wise difference of two vectors (NaN if any is NaN).
template <typename T>
T maxAbsDiff(const Vec3<T>& a, const Vec3<T>& b)
{
    return nanMax(nanMax(std::abs(a.x - b.x), std::abs(a.y - b.y)), std::abs(a.z - b.z));
}

} // namespace hamilton::testing
