#pragma once
/// \file path.h
/// What file names say: the extension, as the formats are chosen by it.

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>

namespace hamilton {

/// The extension of `path` with its dot, in lower case (".exr" for "F.0001.EXR"),
/// or "" when it has none.
inline std::string lowerExtension(const std::string& path)
{
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

} // namespace hamilton
