#pragma once
/// \file atomic_file.h
/// Outputs are written to a temporary name beside the target and renamed into
/// place, so a reader (or an interrupted batch) sees either the old file or a
/// complete new one, never a partial file.

#include <string>

namespace hamilton {

/// A temporary file beside `path`, committed by rename. The destructor removes
/// the temporary when commit() was not called (an exception, an early return).
/// Live temporaries are registered so a signal handler can remove them
/// (removeAllTemporaries).
class AtomicOutput {
public:
    /// Creates the parent directory of `path` if needed and picks the temporary
    /// name `DIR/.NAME.tmp-PID-N` (hidden, same directory, same file system).
    /// The temporary keeps the extension of `path` as a suffix so that writers
    /// that choose a format by extension (OIIO, OpenVDB) still do.
    explicit AtomicOutput(std::string path);
    ~AtomicOutput();
    AtomicOutput(const AtomicOutput&) = delete;
    AtomicOutput& operator=(const AtomicOutput&) = delete;

    /// Where to write.
    const std::string& temporaryPath() const { return mTemporary; }
    const std::string& path() const { return mPath; }
    /// Renames the temporary onto the target. Throws IoError on failure.
    void commit();

private:
    std::string mPath;
    std::string mTemporary;
    bool mCommitted = false;
};

/// Removes every temporary file still registered (for SIGINT/SIGTERM handlers;
/// async-signal-safe: unlink only).
void removeAllTemporaries();

/// Creates `dir` and its parents (no error if it exists). Throws IoError.
void createDirectories(const std::string& dir);

} // namespace hamilton
