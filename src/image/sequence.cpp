#include "image/sequence.h"

#include "image/compare.h"
#include "util/frames.h"
#include "util/path.h"
#include "util/printable.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <set>

namespace hamilton::image {

namespace fs = std::filesystem;

InputKind kindOf(const std::string& input)
{
    if (hasFramePattern(input)) return InputKind::Pattern;
    std::error_code ec;
    if (fs::is_directory(input, ec)) return InputKind::Directory;
    return InputKind::File;
}

bool isImageFile(const std::string& path)
{
    static const std::set<std::string> kExtensions = {
        ".exr", ".png", ".tif", ".tiff", ".jpg", ".jpeg", ".hdr", ".dpx", ".tga",
        ".bmp", ".webp", ".pfm", ".ppm", ".pgm", ".sgi", ".rgb", ".tx", ".cin"};
    return kExtensions.count(lowerExtension(path)) > 0;
}

std::map<int, std::string> listPattern(const std::string& pattern)
{
    std::map<int, std::string> frames;
    const fs::path parent = fs::path(pattern).parent_path();
    const std::string prefix = parent.empty() ? std::string() : parent.string() + "/";
    std::error_code ec;
    for (fs::directory_iterator it(parent.empty() ? fs::path(".") : parent, ec), end; !ec && it != end;
         it.increment(ec)) {
        const std::string candidate = prefix + it->path().filename().string();
        int frame = 0;
        if (matchFramePattern(pattern, candidate, &frame)) frames[frame] = candidate;
    }
    return frames;
}

std::map<int, std::string> listDirectory(const std::string& dir)
{
    std::map<int, std::string> frames;
    std::error_code ec;
    std::vector<fs::path> files;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.empty() || name[0] == '.' || !isImageFile(it->path().string())) continue;
        files.push_back(it->path());
    }
    std::sort(files.begin(), files.end());
    for (const fs::path& p : files) {
        const std::string stem = p.stem().string();
        size_t end = stem.find_last_of("0123456789");
        if (end == std::string::npos) continue;
        size_t begin = end;
        while (begin > 0 && std::isdigit(static_cast<unsigned char>(stem[begin - 1]))) --begin;
        const std::string digits = stem.substr(begin, end + 1 - begin);
        if (digits.size() > 9) continue;
        const int frame = std::stoi(digits);
        auto [it, inserted] = frames.emplace(frame, p.string());
        if (!inserted)
            throw IncomparableError(printable(dir) + " holds two files for frame " + std::to_string(frame) + ": " +
                                    printable(fs::path(it->second).filename().string()) + " and " +
                                    printable(p.filename().string()));
    }
    return frames;
}

std::map<int, std::string> listFrames(const std::string& input, InputKind kind)
{
    std::map<int, std::string> frames = kind == InputKind::Pattern ? listPattern(input) : listDirectory(input);
    if (frames.empty())
        throw IncomparableError(kind == InputKind::Pattern ? "no files match " + printable(input)
                                                           : "no numbered image files in " + printable(input));
    return frames;
}

std::vector<FramePair> pairFrames(const std::string& a, InputKind kindA, const std::string& b, InputKind kindB)
{
    const std::map<int, std::string> framesA = listFrames(a, kindA), framesB = listFrames(b, kindB);
    std::set<int> frames;
    for (const auto& [f, p] : framesA) frames.insert(f);
    for (const auto& [f, p] : framesB) frames.insert(f);
    auto missing = [](const std::string& input, InputKind kind, int frame) {
        return kind == InputKind::Pattern ? printable(expandFramePattern(input, frame)) + " does not exist"
                                          : "no file for frame " + std::to_string(frame) + " in " + printable(input);
    };
    std::vector<FramePair> pairs;
    for (int f : frames) {
        auto ia = framesA.find(f), ib = framesB.find(f);
        FramePair p{f, ia != framesA.end() ? ia->second : "", ib != framesB.end() ? ib->second : "", ""};
        if (ia == framesA.end()) p.missing = missing(a, kindA, f);
        if (ib == framesB.end()) p.missing = missing(b, kindB, f);
        pairs.push_back(p);
    }
    return pairs;
}

std::vector<FramePair> comparisonPairs(const std::string& a, const std::string& b)
{
    const InputKind kindA = kindOf(a), kindB = kindOf(b);
    if (kindA == InputKind::File && kindB == InputKind::File) return {{std::nullopt, a, b, ""}};
    if (kindA == InputKind::File || kindB == InputKind::File) {
        const std::string& file = kindA == InputKind::File ? a : b;
        const std::string& seq = kindA == InputKind::File ? b : a;
        throw IncomparableError(printable(file) + " is one image, " + printable(seq) + " is a sequence");
    }
    return pairFrames(a, kindA, b, kindB);
}

} // namespace hamilton::image
