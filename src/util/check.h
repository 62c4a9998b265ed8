#pragma once
/// \file check.h
/// Invariant checks (pbrt's DCHECK): HAMILTON_CHECK(condition) aborts with the
/// condition, file and line when it is false, in builds without NDEBUG (Debug and
/// the sanitizer build of tools/setup.sh sanitize); in Release the condition is not
/// evaluated and costs nothing. For what the code relies on and a caller cannot
/// cause (slot states, band bounds, buffer sizes, SIMD tail lanes), not for input:
/// bad input is an error with a message (util/error.h).

namespace hamilton::detail {

/// Prints "hamilton: check failed: EXPR at FILE:LINE" to stderr and aborts.
[[noreturn]] void checkFailed(const char* expression, const char* file, int line) noexcept;

} // namespace hamilton::detail

#ifdef NDEBUG
#define HAMILTON_CHECK(condition) static_cast<void>(sizeof(static_cast<bool>(condition)))
#else
#define HAMILTON_CHECK(condition) \
    ((condition) ? static_cast<void>(0) : ::hamilton::detail::checkFailed(#condition, __FILE__, __LINE__))
#endif

/// Whether HAMILTON_CHECK is active in this build.
namespace hamilton {
#ifdef NDEBUG
inline constexpr bool kChecksEnabled = false;
#else
inline constexpr bool kChecksEnabled = true;
#endif
} // namespace hamilton
