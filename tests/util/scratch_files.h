#pragma once
/// \file scratch_files.h
/// Files for the tests that write real ones: a folder of their own under the build
/// folder (tests/scratch/NAME), and a file read back whole.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace hamilton::testing {

/// tests/scratch/NAME under the build folder, removed with what it held (not made
/// again: a test of a writer that makes its folder starts without it).
inline std::filesystem::path scratchPath(const char* name)
{
    const std::filesystem::path dir = std::filesystem::path(HAMILTON_BINARY_DIR) / "tests" / "scratch" / name;
    std::filesystem::remove_all(dir);
    return dir;
}

/// scratchPath(name), made again empty.
inline std::filesystem::path emptyScratch(const char* name)
{
    const std::filesystem::path dir = scratchPath(name);
    std::filesystem::create_directories(dir);
    return dir;
}

/// The bytes of `path` ("" when it cannot be read).
inline std::string readAll(const std::filesystem::path& path)
{
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

} // namespace hamilton::testing
