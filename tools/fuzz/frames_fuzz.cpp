// Fuzz target: frame lists and frame patterns (util/frames.h).
//
// Input: a frame list, a NUL byte, a frame pattern: "1-120x2,200" NUL "out/a.####.exr".
// Expected: a list or a ValueError. Then, what frames.h promises: no frame twice,
// every frame within the ±10^9 the parser accepts, and, for a pattern with a
// placeholder, matchFramePattern(p, expandFramePattern(p, f)) gives f back for the
// listed frames and a few extremes. Anything else is a finding.
//
// fuzz-links: hamilton_util

#include "fuzz_input.h"

#include "util/error.h"
#include "util/frames.h"

#include <algorithm>

using namespace hamilton;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    const std::vector<std::string> parts = fuzz::splitInput(data, size, '\0');
    const std::string& list = parts[0];
    const std::string pattern = parts.size() > 1 ? parts[1] : "";

    std::vector<int> frames;
    try {
        frames = parseFrameList(list);
    } catch (const ValueError&) {
        // rejected with a message: fine; the pattern is still tried below
    }
    std::vector<int> sorted = frames; // lists hold up to 10^6 frames: sort, not a std::set
    std::sort(sorted.begin(), sorted.end());
    const auto twice = std::adjacent_find(sorted.begin(), sorted.end());
    if (twice != sorted.end()) fuzz::invariantFailed("frame " + std::to_string(*twice) + " listed twice");
    if (!sorted.empty() && (sorted.front() < -1000000000 || sorted.back() > 1000000000))
        fuzz::invariantFailed("a frame is out of range");

    const bool hasPattern = hasFramePattern(pattern);
    std::vector<int> tries = {0, 1, -1, 7, 1000000000, -1000000000};
    for (size_t i = 0; i < frames.size() && i < 8; ++i) tries.push_back(frames[i]);
    for (int f : tries) {
        const std::string name = expandFramePattern(pattern, f);
        if (!hasPattern) {
            if (name != pattern) fuzz::invariantFailed("a pattern without a placeholder changed: " + name);
            continue;
        }
        int back = 0;
        if (!matchFramePattern(pattern, name, &back) || back != f)
            fuzz::invariantFailed("frame " + std::to_string(f) + " does not match back from '" + name + "'");
    }
    return 0;
}
