#pragma once
/// \file format.h
/// The one way Hamilton turns numbers into text: messages, `hamilton check`,
/// reports and scripts all print a value the same way.

#include <string>

namespace hamilton {

/// The shortest text that reads back to the same double ("0.1", "3", "1e+20");
/// "nan", "inf" and "-inf" for the non-finite values.
std::string formatNumber(double v);

/// `v` rounded to `significant` significant digits (printf's %.*g: "0.00123",
/// "1.23e+06"); non-finite values as formatNumber.
std::string formatNumber(double v, int significant);

/// As formatNumber, with ".0" appended to integral values ("3.0"), so the text
/// reads back as a TOML float.
std::string formatReal(double v);

/// Bytes as "12.34 GiB", or "56.7 MiB" below 1 GiB.
std::string formatBytes(double bytes);

/// "1 frame", "3 frames": `count` and the noun, singular where the count is one.
/// `plural` defaults to the singular with an "s".
std::string countOf(long long count, const std::string& singular, const std::string& plural = "");

} // namespace hamilton
