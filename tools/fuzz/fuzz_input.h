#pragma once
/// \file fuzz_input.h
/// Helpers shared by the libFuzzer targets of tools/fuzz: splitting one input into
/// fields, and handing bytes to code that reads files.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <unistd.h>

namespace hamilton::fuzz {

/// The input split at every `separator` byte: {"a", "b", ""} for "a<sep>b<sep>".
inline std::vector<std::string> splitInput(const uint8_t* data, size_t size, char separator)
{
    std::vector<std::string> parts(1);
    for (size_t i = 0; i < size; ++i) {
        const char c = static_cast<char>(data[i]);
        if (c == separator) parts.emplace_back();
        else parts.back() += c;
    }
    return parts;
}

/// A file holding the fuzz input, named NAME with `extension` in $TMPDIR (or /tmp),
/// one per process (libFuzzer's -fork and -jobs run several), removed at exit.
class TemporaryFile {
public:
    explicit TemporaryFile(const std::string& extension)
    {
        const char* dir = std::getenv("TMPDIR");
        mPath = std::string(dir && *dir ? dir : "/tmp") + "/hamilton-fuzz-" + std::to_string(::getpid()) + extension;
    }
    ~TemporaryFile() { std::remove(mPath.c_str()); }
    TemporaryFile(const TemporaryFile&) = delete;
    TemporaryFile& operator=(const TemporaryFile&) = delete;

    /// Replaces the file's contents by `size` bytes at `data`; the path.
    const std::string& write(const uint8_t* data, size_t size)
    {
        std::FILE* f = std::fopen(mPath.c_str(), "wb");
        if (!f || (size > 0 && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
            std::perror(mPath.c_str());
            std::abort(); // the harness, not the code under test, failed
        }
        return mPath;
    }

private:
    std::string mPath;
};

/// Stops the run with a message: an invariant of the code under test does not hold.
[[noreturn]] inline void invariantFailed(const std::string& message)
{
    std::fprintf(stderr, "fuzz invariant failed: %s\n", message.c_str());
    std::abort();
}

} // namespace hamilton::fuzz
