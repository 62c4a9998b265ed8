#pragma once
/// \file frames.h
/// Frame lists ("5", "1-120x2", "1-10,20-30") and frame patterns
/// ("out/julia.####.exr", "out/julia.%04d.exr").

#include <string>
#include <vector>

namespace hamilton {

/// The most frames one frame list may hold (about 11.5 hours at 24 fps).
constexpr long long kMaxFrameListSize = 1000000;

/// Parses a frame list: comma-separated items, each `N`, `A-B` or `A-BxS` (step S > 0).
/// Frames are returned in the order given, duplicates removed. Negative frames are
/// allowed ("-5", "-10--1"; expandFramePattern writes them as "-0005"). Throws
/// ValueError with the offending text on malformed input, on a reversed range
/// ("5-1"), and on a list of more than kMaxFrameListSize frames (counted before
/// any is listed, so a runaway request costs nothing).
std::vector<int> parseFrameList(const std::string& text);

/// True when `pattern` holds a frame placeholder (a run of '#' or a printf `%0Nd`/`%d`).
bool hasFramePattern(const std::string& pattern);

/// Replaces the placeholder by the frame number: each '#' is one digit
/// (`####` → 0007), `%04d` as printf. A pattern without a placeholder is returned
/// unchanged. Negative frames keep their sign ("-007").
std::string expandFramePattern(const std::string& pattern, int frame);

/// The inverse of expandFramePattern for one file name: the frame number when
/// `path` matches `pattern`, or -1 (with *matched = false) when it does not.
bool matchFramePattern(const std::string& pattern, const std::string& path, int* frame);

} // namespace hamilton
