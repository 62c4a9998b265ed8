#include "util/atomic_file.h"

#include "util/error.h"
#include "util/hash.h"
#include "util/input_file.h"
#include "util/printable.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <csignal>
#include <cstdint>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <sys/syscall.h>
#include <utility>
#include <unistd.h>

namespace hamilton {

namespace {

// A fixed table of live temporaries that a signal handler may walk without
// allocating: slots hold C strings owned by the AtomicOutput objects.
constexpr int kMaxLive = 64;
std::atomic<const char*> gLive[kMaxLive];

/// The same for TemporaryFolder's folders (one file level, which is what they hold).
constexpr int kMaxLiveFolders = 8;
std::atomic<const char*> gLiveFolders[kMaxLiveFolders];

/// Puts `path` in a free slot of `table` (gLive or gLiveFolders).
template <int N>
void registerLive(std::atomic<const char*> (&table)[N], const char* path)
{
    for (auto& slot : table) {
        const char* expected = nullptr;
        if (slot.compare_exchange_strong(expected, path)) return;
    }
}

/// Frees the slot of `table` that holds `path`.
template <int N>
void unregisterLive(std::atomic<const char*> (&table)[N], const char* path)
{
    for (auto& slot : table) {
        const char* expected = path;
        if (slot.compare_exchange_strong(expected, nullptr)) return;
    }
}

/// Removes the files in `path` and then the folder, with async-signal-safe calls
/// only: no opendir (it allocates), the raw getdents64 into a static buffer.
void removeFolderInHandler(const char* path)
{
    const int fd = ::open(path, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return;
    alignas(8) static char buffer[4096];
    for (;;) {
        const long n = ::syscall(SYS_getdents64, fd, buffer, sizeof buffer);
        if (n <= 0) break;
        for (long at = 0; at < n;) {
            // struct linux_dirent64: ino (8), off (8), reclen (2), type (1), name.
            unsigned short reclen;
            std::memcpy(&reclen, buffer + at + 16, sizeof reclen);
            const char* name = buffer + at + 19;
            if (std::strcmp(name, ".") != 0 && std::strcmp(name, "..") != 0) ::unlinkat(fd, name, 0);
            at += reclen;
        }
    }
    ::close(fd);
    ::rmdir(path);
}

std::atomic<unsigned> gCounter{0};

/// The first line of a small file under /proc, or "".
std::string firstLine(const char* path)
{
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    return line;
}

/// This process's "HOST-BOOT-PIDNS" (temporaryOwner without the PID), found once.
const std::string& ownerPrefix()
{
    static const std::string prefix = [] {
        char name[256] = {};
        std::string host;
        if (::gethostname(name, sizeof name - 1) == 0)
            for (const char* c = name; *c && host.size() < 16; ++c)
                if (std::isalnum(static_cast<unsigned char>(*c)) || *c == '-') host += *c;
        if (host.empty()) host = "host";
        std::string boot;
        for (const char c : firstLine("/proc/sys/kernel/random/boot_id"))
            if (std::isxdigit(static_cast<unsigned char>(c)) && boot.size() < 12) boot += c;
        if (boot.empty()) boot = "0";
        // readlink gives "pid:[4026531836]"; the digits are the namespace's inode.
        char link[64] = {};
        std::string ns;
        if (::readlink("/proc/self/ns/pid", link, sizeof link - 1) > 0)
            for (const char* c = link; *c; ++c)
                if (std::isdigit(static_cast<unsigned char>(*c))) ns += *c;
        if (ns.empty()) ns = "0";
        return host + "-" + boot + "-" + ns;
    }();
    return prefix;
}

/// 16 random hex digits.
std::string randomHex()
{
    static std::mutex mutex;
    static std::mt19937_64 engine = [] {
        std::random_device device;
        std::seed_seq seed{device(), device(), device(), device(), unsigned(::getpid())};
        return std::mt19937_64(seed);
    }();
    std::uint64_t v;
    {
        const std::lock_guard<std::mutex> lock(mutex);
        v = engine() ^ gCounter++;
    }
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(v));
    return text;
}

/// The longest OWNER temporaryOwner() gives: HOST (16) - BOOT (12) - PIDNS (a
/// 32-bit inode: 10 digits) - PID (pid_max is at most 2^22: 7 digits).
constexpr std::size_t kMaxOwner = 16 + 1 + 12 + 1 + 10 + 1 + 7;

/// "s" with every occurrence of "from" replaced by "to".
std::string replaced(std::string s, const std::string& from, const std::string& to)
{
    if (from.empty()) return s;
    for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
        s.replace(at, from.size(), to);
    return s;
}

} // namespace

std::string temporaryStem(const std::string& path)
{
    const std::filesystem::path target(path);
    const std::string stem = target.stem().string();
    // ".STEM.tmp-OWNER-RANDOM.EXT" within NAME_MAX (255 bytes) for the longest OWNER,
    // and for a sibling of the temporary whose suffix has up to 8 bytes in place of
    // .EXT (the movie's ".frames" folder of pictures).
    const std::size_t fixed = 1 + 5 + kMaxOwner + 1 + 16 + std::max<std::size_t>(target.extension().string().size(), 8);
    if (fixed + stem.size() <= kMaxFileName) return stem;
    const std::string tag = "~" + hex16(fnv1a(stem)).substr(0, 8);
    std::size_t keep = kMaxFileName > fixed + tag.size() ? kMaxFileName - fixed - tag.size() : 0;
    // Never cut inside a UTF-8 sequence (a continuation byte is 10xxxxxx).
    while (keep > 0 && (static_cast<unsigned char>(stem[keep]) & 0xc0) == 0x80) --keep;
    return stem.substr(0, keep) + tag;
}

std::string temporaryOwner(long pid)
{
    return ownerPrefix() + "-" + std::to_string(pid < 0 ? long(::getpid()) : pid);
}

int removeStaleTemporaries(const std::string& path)
{
    namespace fs = std::filesystem;
    const fs::path target(path);
    const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    const std::string prefix = "." + temporaryStem(path) + ".tmp-" + ownerPrefix() + "-";
    const std::string extension = target.extension().string();
    int removed = 0;
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        // ".NAME.tmp-" OWNERPREFIX "-" PID "-" 16 hex digits EXT, and nothing else.
        if (name.size() <= prefix.size() + 18 + extension.size() || name.rfind(prefix, 0) != 0 ||
            name.compare(name.size() - extension.size(), extension.size(), extension) != 0)
            continue;
        const std::string rest = name.substr(prefix.size(), name.size() - prefix.size() - extension.size());
        const std::size_t dash = rest.find('-');
        if (dash == std::string::npos || dash == 0 || rest.size() - dash - 1 != 16 ||
            rest.find_first_not_of("0123456789") != dash ||
            rest.find_first_not_of("0123456789abcdef", dash + 1) != std::string::npos)
            continue;
        const long pid = std::strtol(rest.c_str(), nullptr, 10);
        if (pid <= 0 || pid == long(::getpid())) continue; // ours: its writer removes it
        if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue; // alive (EPERM: another user's)
        if (fs::remove(it->path(), ec)) ++removed;
        ec.clear();
    }
    return removed;
}

void createDirectories(const std::string& dir)
{
    if (dir.empty()) return;
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw IoError("cannot create directory " + quotedName(dir) + ": " + ec.message());
}

void checkOutputPath(const std::string& path)
{
    std::error_code ec;
    const std::filesystem::file_status st = std::filesystem::status(path, ec);
    if (std::filesystem::is_directory(st))
        throw IoError("cannot write " + quotedName(path) + ": it is a directory (expected a file name, such as " +
                      quotedName((std::filesystem::path(path) / "frame.####.exr").string()) + ")");
    if (const std::optional<std::string> what = notRegularFile(path))
        throw IoError("cannot write " + quotedName(path) + ": it " + *what +
                      "; outputs are written to a temporary beside the target and renamed onto it, so the "
                      "target must be a file name");
}

std::string writeProbeFailure(const std::string& dir)
{
    const std::string probe = (std::filesystem::path(dir.empty() ? "." : dir) /
                               (".hamilton-probe-" + std::to_string(::getpid()) + "-" + std::to_string(gCounter++)))
                                  .string();
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd < 0) return std::strerror(errno);
    std::string reason;
    static const std::string block(64 * 1024, '\0');
    for (size_t done = 0; done < block.size() && reason.empty();) {
        const ssize_t n = ::write(fd, block.data() + done, block.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) reason = std::strerror(n < 0 ? errno : ENOSPC);
        else done += size_t(n);
    }
    if (reason.empty() && ::fsync(fd) != 0) reason = std::strerror(errno);
    if (::close(fd) != 0 && reason.empty()) reason = std::strerror(errno);
    ::unlink(probe.c_str());
    return reason;
}

AtomicOutput::AtomicOutput(std::string path, OutputKind kind) : mPath(std::move(path)), mKind(kind)
{
    checkOutputTarget(mPath, mKind);
    const std::filesystem::path target(mPath);
    createDirectories(target.parent_path().string());
    const std::string name = "." + temporaryStem(mPath) + ".tmp-" + temporaryOwner() + "-" + randomHex() +
                             target.extension().string();
    mTemporary = (target.parent_path() / name).string();
    registerLive(gLive, mTemporary.c_str());
}

AtomicOutput::~AtomicOutput()
{
    unregisterLive(gLive, mTemporary.c_str());
    if (!mCommitted) std::remove(mTemporary.c_str());
}

void AtomicOutput::fail(const std::string& detail) const
{
    // The failed temporary still holds its space, so a full disk stays full
    // for the probe.
    const std::string reason = writeProbeFailure(std::filesystem::path(mPath).parent_path().string());
    // A writer's words name the file it wrote, the temporary: the user's name instead.
    throw IoError("cannot write " + quotedName(mPath) + ": " + (reason.empty() ? replaced(detail, mTemporary, mPath) : reason));
}

void AtomicOutput::writeBytes(const void* data, std::size_t size, unsigned mode) const
{
    const int fd = ::open(mTemporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, mode_t(mode));
    if (fd < 0) throw IoError("cannot write " + quotedName(mPath) + ": " + std::strerror(errno));
    std::string reason;
    const char* bytes = static_cast<const char*>(data);
    for (std::size_t done = 0; done < size && reason.empty();) {
        const ssize_t n = ::write(fd, bytes + done, size - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) reason = std::strerror(n < 0 ? errno : ENOSPC);
        else done += std::size_t(n);
    }
    if (::close(fd) != 0 && reason.empty()) reason = std::strerror(errno);
    if (!reason.empty()) throw IoError("cannot write " + quotedName(mPath) + ": " + reason);
}

void AtomicOutput::commit()
{
    checkOutputTarget(mPath, mKind);
    if (std::rename(mTemporary.c_str(), mPath.c_str()) != 0) {
        const std::string reason = std::strerror(errno);
        throw IoError("cannot write " + quotedName(mPath) + ": " + reason);
    }
    mCommitted = true;
    unregisterLive(gLive, mTemporary.c_str());
}

void writeTextFile(const std::string& path, const std::string& text, OutputKind kind, unsigned mode)
{
    AtomicOutput out(path, kind);
    out.writeBytes(text.data(), text.size(), mode);
    out.commit();
}

TemporaryFolder::TemporaryFolder(std::string path) : mPath(std::move(path))
{
    createDirectories(mPath);
    registerLive(gLiveFolders, mPath.c_str());
}

TemporaryFolder::~TemporaryFolder()
{
    unregisterLive(gLiveFolders, mPath.c_str());
    std::error_code ec;
    std::filesystem::remove_all(mPath, ec);
}

void removeAllTemporaries()
{
    for (auto& slot : gLive) {
        const char* path = slot.load();
        if (path) ::unlink(path);
    }
    for (auto& slot : gLiveFolders) {
        const char* path = slot.load();
        if (path) removeFolderInHandler(path);
    }
}

} // namespace hamilton
