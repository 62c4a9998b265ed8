#include "util/frames.h"

#include "util/error.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <utility>

namespace hamilton {

namespace {

/// Parses an optionally signed decimal integer occupying all of `text`.
bool parseInt(const std::string& text, int* value)
{
    if (text.empty()) return false;
    size_t i = (text[0] == '-' || text[0] == '+') ? 1 : 0;
    if (i == text.size()) return false;
    long long v = 0;
    for (; i < text.size(); ++i) {
        if (!std::isdigit(static_cast<unsigned char>(text[i]))) return false;
        v = v * 10 + (text[i] - '0');
        if (v > 1000000000LL) return false;
    }
    *value = int(text[0] == '-' ? -v : v);
    return true;
}

[[noreturn]] void badFrames(const std::string& text, const std::string& item)
{
    throw ValueError("invalid frame list '" + text + "' at '" + item +
                     "': expected N, A-B or A-BxS, comma-separated (e.g. 1-120x2,200)");
}

/// The placeholder of a pattern: [begin, end) and the digit count (0 for bare %d).
struct Placeholder {
    size_t begin = std::string::npos, end = 0;
    int digits = 0;
};

Placeholder findPlaceholder(const std::string& p)
{
    Placeholder ph;
    // The last run of '#' wins (directories may not hold one, but be safe).
    size_t hash = p.rfind('#');
    if (hash != std::string::npos) {
        size_t b = hash;
        while (b > 0 && p[b - 1] == '#') --b;
        ph.begin = b;
        ph.end = hash + 1;
        ph.digits = int(hash + 1 - b);
        return ph;
    }
    for (size_t i = p.find('%'); i != std::string::npos; i = p.find('%', i + 1)) {
        size_t j = i + 1;
        if (j < p.size() && p[j] == '0') ++j;
        // The width. One wider than a file name can be (NAME_MAX, 255 bytes) is no
        // placeholder; counting stops above it, so "%09999999999d" cannot overflow.
        constexpr int kMaxWidth = 255;
        int digits = 0;
        for (; j < p.size() && std::isdigit(static_cast<unsigned char>(p[j])); ++j)
            digits = std::min(digits * 10 + (p[j] - '0'), kMaxWidth + 1);
        if (j < p.size() && p[j] == 'd' && digits <= kMaxWidth) {
            ph.begin = i;
            ph.end = j + 1;
            ph.digits = digits;
            return ph;
        }
    }
    return ph;
}

std::string padded(int frame, int digits)
{
    std::string s = std::to_string(frame < 0 ? -frame : frame);
    if (int(s.size()) < digits) s.insert(0, size_t(digits) - s.size(), '0');
    return frame < 0 ? "-" + s : s;
}

} // namespace

std::vector<int> parseFrameList(const std::string& text)
{
    struct Item {
        int first, last, step;
    };
    // Parse every item and count the frames before listing any, so that a
    // runaway request ("1-1000000000") is refused at once, not after gigabytes.
    std::vector<Item> items;
    long long count = 0;
    if (text.empty()) badFrames(text, text);
    size_t start = 0;
    while (start <= text.size()) {
        size_t comma = text.find(',', start);
        std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        int first = 0, last = 0, step = 1;
        // A range's '-' is the first '-' after position 0 (so "-5" is a single frame).
        size_t dash = item.find('-', 1);
        if (dash == std::string::npos) {
            if (!parseInt(item, &first)) badFrames(text, item);
            last = first;
        } else {
            std::string rest = item.substr(dash + 1);
            size_t x = rest.find('x');
            if (!parseInt(item.substr(0, dash), &first) ||
                !parseInt(rest.substr(0, x), &last) ||
                (x != std::string::npos && !parseInt(rest.substr(x + 1), &step)) || step <= 0)
                badFrames(text, item);
            if (last < first)
                throw ValueError("invalid frame list '" + text + "' at '" + item + "': the range is reversed (" +
                                 std::to_string(first) + " > " + std::to_string(last) + "); write " +
                                 std::to_string(last) + "-" + std::to_string(first));
        }
        items.push_back({first, last, step});
        count += (static_cast<long long>(last) - first) / step + 1;
        if (count > kMaxFrameListSize)
            throw ValueError("frame list '" + text + "' asks for more than " + std::to_string(kMaxFrameListSize) +
                             " frames (the most one command renders); split it into several commands or a farm");
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    std::vector<int> all;
    all.reserve(size_t(count));
    for (const Item& it : items)
        for (long long f = it.first; f <= it.last; f += it.step) all.push_back(int(f));
    // Duplicates keep their first place. Sorting copies of (frame, place) is several
    // times cheaper than a std::set at the largest lists (one allocation, not one a frame).
    std::vector<std::pair<int, std::size_t>> order(all.size());
    for (std::size_t i = 0; i < all.size(); ++i) order[i] = {all[i], i};
    std::sort(order.begin(), order.end());
    std::vector<char> keep(all.size(), 0);
    for (std::size_t i = 0; i < order.size(); ++i)
        if (i == 0 || order[i].first != order[i - 1].first) keep[order[i].second] = 1;
    std::vector<int> frames;
    frames.reserve(all.size());
    for (std::size_t i = 0; i < all.size(); ++i)
        if (keep[i]) frames.push_back(all[i]);
    return frames;
}

bool hasFramePattern(const std::string& pattern)
{
    return findPlaceholder(pattern).begin != std::string::npos;
}

std::string expandFramePattern(const std::string& pattern, int frame)
{
    Placeholder ph = findPlaceholder(pattern);
    if (ph.begin == std::string::npos) return pattern;
    return pattern.substr(0, ph.begin) + padded(frame, ph.digits) + pattern.substr(ph.end);
}

bool matchFramePattern(const std::string& pattern, const std::string& path, int* frame)
{
    Placeholder ph = findPlaceholder(pattern);
    if (ph.begin == std::string::npos) return false;
    const std::string prefix = pattern.substr(0, ph.begin);
    const std::string suffix = pattern.substr(ph.end);
    if (path.size() < prefix.size() + suffix.size() + 1) return false;
    if (path.compare(0, prefix.size(), prefix) != 0) return false;
    if (path.compare(path.size() - suffix.size(), suffix.size(), suffix) != 0) return false;
    std::string digits = path.substr(prefix.size(), path.size() - prefix.size() - suffix.size());
    int value = 0;
    if (!parseInt(digits, &value) || digits[0] == '+') return false;
    // '#' patterns fix the width (unless the number needs more digits).
    if (ph.digits > 0 && padded(value, ph.digits) != digits) return false;
    if (frame) *frame = value;
    return true;
}

} // namespace hamilton
