#pragma once
/// \file frames.h
/// Frame lists ("5", "1-120x2", "1-10,20-30") and frame patterns
/// ("out/julia.####.exr", "out/julia.%04d.exr").

#include <string>
#include <vector>

namespace hamilton {

/// Parses a frame list: comma-separated items, each `N`, `A-B` or `A-BxS` (step S > 0).
/// Frames are returned in the order given, duplicates removed. Throws ValueError
/// with the offending text on malformed input.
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
