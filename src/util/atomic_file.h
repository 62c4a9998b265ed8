#pragma once
/// \file atomic_file.h
/// Outputs are written to a temporary name beside the target and renamed into
/// place, so a reader (or an interrupted batch) sees either the old file or a
/// complete new one, never a partial file.

#include "util/output_kind.h"

#include <cstddef>
#include <string>

namespace hamilton {

/// A temporary file beside `path`, committed by rename. The destructor removes
/// the temporary when commit() was not called (an exception, an early return).
/// Live temporaries are registered so a signal handler can remove them
/// (removeAllTemporaries).
class AtomicOutput {
public:
    /// Creates the parent directory of `path` if needed and picks the temporary
    /// name `DIR/.NAME.tmp-OWNER-RANDOM.EXT` (hidden, same directory, same file
    /// system; NAME is temporaryStem(path), short enough for any valid `path`;
    /// OWNER is temporaryOwner(), RANDOM 16 hex digits, so that names are
    /// unique across hosts that share the directory and across PID namespaces).
    /// Every error names `path`, never the temporary.
    /// The temporary keeps the extension of `path` as a suffix so that writers
    /// that choose a format by extension (OIIO, OpenVDB) still do. First
    /// checkOutputTarget(path, kind): a name of another kind's extension, or a file
    /// there that is not empty and not of `kind`, is refused (IoError) before
    /// anything is written.
    AtomicOutput(std::string path, OutputKind kind);
    ~AtomicOutput();
    AtomicOutput(const AtomicOutput&) = delete;
    AtomicOutput& operator=(const AtomicOutput&) = delete;

    /// Where to write.
    const std::string& temporaryPath() const { return mTemporary; }
    const std::string& path() const { return mPath; }
    /// Writes `size` bytes at `data` to the temporary (created with `mode` less the
    /// umask, or truncated), checking every write(2) and the close; on failure
    /// throws IoError "cannot write 'PATH': REASON" in the system's words ("No
    /// space left on device", "File too large").
    void writeBytes(const void* data, std::size_t size, unsigned mode = 0644) const;
    /// Renames the temporary onto the target, after checkOutputTarget once more (a
    /// file may have appeared there while this one was written). Call it only after the writer's
    /// stream and close were checked (on failure call fail(): the destructor then
    /// removes the temporary, never renamed). Throws IoError on failure. (No
    /// fsync: write(2) reports a full disk at once on local file systems, and a
    /// flush per frame would cost batches more than the frame's compression.)
    void commit();
    /// For a writer that failed (OpenEXR's "File output failed", a short VDB):
    /// throws IoError "cannot write 'PATH': REASON", where REASON is the system's
    /// own words when writing beside the target fails now ("No space left on
    /// device", "Permission denied", "Read-only file system"), else `detail`
    /// with the temporary's path in it replaced by PATH.
    [[noreturn]] void fail(const std::string& detail) const;

private:
    std::string mPath;
    std::string mTemporary;
    OutputKind mKind;
    bool mCommitted = false;
};

/// The longest file name (one path component) Linux file systems take: NAME_MAX.
inline constexpr std::size_t kMaxFileName = 255;

/// The NAME of the temporaries for `path` (`.NAME.tmp-OWNER-RANDOM.EXT`): the
/// stem of `path`, or, where a temporary named by it could pass kMaxFileName (a
/// stem over 176 bytes, in a name that is itself valid), its first bytes (never part of
/// a UTF-8 character), '~' and the first 8 hex digits of the whole stem's FNV-1a:
/// the same for every writer of `path` (clean-up finds them by it), different for
/// two long names that share their beginning.
std::string temporaryStem(const std::string& path);

/// Who writes a temporary, as its name says it: "HOST-BOOT-PIDNS-PID", HOST the
/// host name (letters, digits and '-' only, at most 16), BOOT the first 12 hex
/// digits of the kernel's boot id (one per machine and boot), PIDNS the inode of
/// the PID namespace and PID the process id in it (`pid`, or this process's).
/// Two writers with the same HOST-BOOT-PIDNS share a process table, so kill(2)
/// tells whether the other is still alive.
std::string temporaryOwner(long pid = -1);

/// Removes the temporaries that a killed run left beside `path`, only where they
/// are provably stale: named `.NAME.tmp-OWNER-RANDOM.EXT` for `path`, with OWNER on
/// this host, boot and PID namespace and a PID that no longer exists (kill(2) says
/// ESRCH). Another host's, another namespace's, a live process's (any user's) and
/// a name of another form are left alone. Returns how many were removed.
int removeStaleTemporaries(const std::string& path);

/// A folder of temporary files (a movie's pictures), created by the constructor and
/// removed with everything in it by the destructor. Registered, as AtomicOutput's
/// temporaries are, so that removeAllTemporaries (a second signal) removes it too.
class TemporaryFolder {
public:
    /// Creates `path` (and its parents); throws IoError when it cannot.
    explicit TemporaryFolder(std::string path);
    ~TemporaryFolder();
    TemporaryFolder(const TemporaryFolder&) = delete;
    TemporaryFolder& operator=(const TemporaryFolder&) = delete;
    const std::string& path() const { return mPath; }

private:
    std::string mPath;
};

/// Removes every temporary file and folder still registered (for SIGINT/SIGTERM
/// handlers; async-signal-safe: open, getdents64, unlinkat, rmdir and unlink only).
void removeAllTemporaries();

/// Throws IoError when `path` cannot be an output file: it is a directory, or
/// something other than a regular file (a device such as /dev/null, a pipe),
/// which cannot be replaced by renaming a temporary onto it.
void checkOutputPath(const std::string& path);

/// Why writing in `dir` fails now, in the system's words, or "" when a probe
/// file of 64 KiB can be written, flushed and removed there.
std::string writeProbeFailure(const std::string& dir);

/// Creates `dir` and its parents (no error if it exists). Throws IoError.
void createDirectories(const std::string& dir);

/// Writes `text` to `path` through AtomicOutput (a file of `kind`): the temporary
/// is created with permissions `mode` less the umask (as open(2) does; 0755 for a
/// script), every write and the close are checked, and only a complete file is
/// renamed onto `path`. Throws IoError "cannot write 'PATH': REASON".
void writeTextFile(const std::string& path, const std::string& text, OutputKind kind, unsigned mode = 0644);

} // namespace hamilton
