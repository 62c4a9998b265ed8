#pragma once
/// \file hash.h
/// FNV-1a (Fowler, Noll, Vo), 64 bits: the one hash behind scene hashes, farm job
/// names and mesh identities. Not cryptographic; stable across builds and machines.

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace hamilton {

inline constexpr std::uint64_t kFnv1aOffset = 14695981039346656037ull; ///< FNV-1a's 64-bit offset basis

/// FNV-1a of `text`, continued from `h` (pass a previous result to chain strings).
inline std::uint64_t fnv1a(std::string_view text, std::uint64_t h = kFnv1aOffset)
{
    for (const unsigned char c : text) {
        h ^= c;
        h *= 1099511628211ull; // the 64-bit FNV prime
    }
    return h;
}

/// `h` as 16 lowercase hexadecimal digits.
inline std::string hex16(std::uint64_t h)
{
    char buffer[17];
    std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(h));
    return buffer;
}

} // namespace hamilton
