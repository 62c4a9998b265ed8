#include "image/png_structure.h"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>

namespace hamilton::image {

namespace {

struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};

std::uint32_t bigEndian(const unsigned char* b)
{
    return std::uint32_t(b[0]) << 24 | std::uint32_t(b[1]) << 16 | std::uint32_t(b[2]) << 8 | std::uint32_t(b[3]);
}

/// A chunk type as text, its four bytes as they are when they are letters (as
/// the format requires), else "?".
std::string typeName(const unsigned char* t)
{
    std::string name;
    for (int i = 0; i < 4; ++i) name += (t[i] >= 'A' && t[i] <= 'Z') || (t[i] >= 'a' && t[i] <= 'z') ? char(t[i]) : '?';
    return name;
}

} // namespace

std::string pngStructureProblem(const std::string& path)
{
    static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    const std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
    if (!file) return ""; // the codec says why it cannot be opened
    std::FILE* f = file.get();
    unsigned char signature[8];
    if (std::fread(signature, 1, 8, f) != 8 || std::memcmp(signature, kSignature, 8) != 0) return "";
    if (std::fseek(f, 0, SEEK_END) != 0) return "";
    const long size = std::ftell(f);
    if (size < 0) return "";
    const std::uint64_t fileSize = std::uint64_t(size);

    std::uint64_t at = 8;
    bool sawIdat = false;
    for (int index = 0;; ++index) {
        unsigned char head[8];
        if (at + 8 > fileSize || std::fseek(f, long(at), SEEK_SET) != 0 || std::fread(head, 1, 8, f) != 8)
            return index == 0 ? "it is not a whole PNG: the file ends at byte " + std::to_string(fileSize) +
                                    ", before its IHDR chunk"
                              : "it is not a whole PNG: the file ends at byte " + std::to_string(fileSize) +
                                    " with no IEND chunk (cut short?)";
        const std::uint32_t length = bigEndian(head);
        const std::string type = typeName(head + 4);
        const std::string chunk = "chunk " + type + " at byte " + std::to_string(at);
        // Lengths above 2^31 - 1 are invalid (§5.3).
        if (length > 0x7fffffffu) return "it is not a whole PNG: " + chunk + " declares " + std::to_string(length) +
                                          " bytes (at most 2147483647 are allowed)";
        const std::uint64_t end = at + 12 + length; // length, type, data, CRC
        if (end > fileSize)
            return "it is not a whole PNG: " + chunk + " declares " + std::to_string(length) +
                   " bytes, but the file ends at byte " + std::to_string(fileSize) + " (cut short?)";
        if (index == 0 && (type != "IHDR" || length != 13))
            return "it is not a whole PNG: its first chunk is " + type + " of " + std::to_string(length) +
                   " bytes (expected IHDR of 13)";
        if (type == "IDAT") sawIdat = true;
        if (type == "IEND") {
            if (!sawIdat) return "it is not a whole PNG: " + chunk + " comes before any IDAT chunk (no pixels)";
            return "";
        }
        at = end;
    }
}

} // namespace hamilton::image
