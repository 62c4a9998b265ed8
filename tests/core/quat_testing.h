#pragma once
/// \file quat_testing.h
/// Helpers shared by the quaternion, rotation and interpolation tests.

#include "util/error.h"
#include "core/quat.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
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

/// The largest component-wise difference of two quaternions.
template <typename T>
T maxAbsDiff(const Quat<T>& a, const Quat<T>& b)
{
    return std::max(std::max(std::abs(a.w - b.w), std::abs(a.x - b.x)),
                    std::max(std::abs(a.y - b.y), std::abs(a.z - b.z)));
}

/// The largest component-wise difference of two vectors.
template <typename T>
T maxAbsDiff(const Vec3<T>& a, const Vec3<T>& b)
{
    return std::max(std::max(std::abs(a.x - b.x), std::abs(a.y - b.y)), std::abs(a.z - b.z));
}

} // namespace hamilton::testing
