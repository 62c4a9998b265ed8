#include "util/atomic_file.h"

#include "util/error.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <unistd.h>

namespace hamilton {

namespace {

// A fixed table of live temporaries that a signal handler may walk without
// allocating: slots hold C strings owned by the AtomicOutput objects.
constexpr int kMaxLive = 64;
std::atomic<const char*> gLive[kMaxLive];

void registerLive(const char* path)
{
    for (auto& slot : gLive) {
        const char* expected = nullptr;
        if (slot.compare_exchange_strong(expected, path)) return;
    }
}

void unregisterLive(const char* path)
{
    for (auto& slot : gLive) {
        const char* expected = path;
        if (slot.compare_exchange_strong(expected, nullptr)) return;
    }
}

std::atomic<unsigned> gCounter{0};

} // namespace

void createDirectories(const std::string& dir)
{
    if (dir.empty()) return;
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw IoError("cannot create directory '" + dir + "': " + ec.message());
}

void checkOutputPath(const std::string& path)
{
    std::error_code ec;
    const std::filesystem::file_status st = std::filesystem::status(path, ec);
    if (std::filesystem::is_directory(st))
        throw IoError("cannot write '" + path + "': it is a directory (expected a file name, such as '" +
                      (std::filesystem::path(path) / "frame.####.exr").string() + "')");
    if (std::filesystem::exists(st) && !std::filesystem::is_regular_file(st))
        throw IoError("cannot write '" + path +
                      "': it is not a regular file (a device or a pipe); outputs are written to a temporary "
                      "beside the target and renamed onto it, so the target must be a file name");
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

AtomicOutput::AtomicOutput(std::string path) : mPath(std::move(path))
{
    checkOutputPath(mPath);
    const std::filesystem::path target(mPath);
    createDirectories(target.parent_path().string());
    const std::string name = "." + target.stem().string() + ".tmp-" + std::to_string(::getpid()) +
                             "-" + std::to_string(gCounter++) + target.extension().string();
    mTemporary = (target.parent_path() / name).string();
    registerLive(mTemporary.c_str());
}

AtomicOutput::~AtomicOutput()
{
    unregisterLive(mTemporary.c_str());
    if (!mCommitted) std::remove(mTemporary.c_str());
}

void AtomicOutput::fail(const std::string& detail) const
{
    // The failed temporary still holds its space, so a full disk stays full
    // for the probe.
    const std::string reason = writeProbeFailure(std::filesystem::path(mPath).parent_path().string());
    throw IoError("cannot write '" + mPath + "': " + (reason.empty() ? detail : reason));
}

void AtomicOutput::commit()
{
    if (std::rename(mTemporary.c_str(), mPath.c_str()) != 0) {
        const std::string reason = std::strerror(errno);
        throw IoError("cannot rename '" + mTemporary + "' to '" + mPath + "': " + reason);
    }
    mCommitted = true;
    unregisterLive(mTemporary.c_str());
}

void writeTextFile(const std::string& path, const std::string& text, unsigned mode)
{
    AtomicOutput out(path);
    // Create the temporary with the mode (the umask applies), then stream into it.
    const int fd = ::open(out.temporaryPath().c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, mode_t(mode));
    if (fd < 0) throw IoError("cannot write '" + path + "': " + std::strerror(errno));
    ::close(fd);
    {
        std::ofstream file(out.temporaryPath(), std::ios::binary | std::ios::trunc);
        file << text;
        file.close();
        if (!file) out.fail("the stream failed");
    }
    out.commit();
}

void removeAllTemporaries()
{
    for (auto& slot : gLive) {
        const char* path = slot.load();
        if (path) ::unlink(path);
    }
}

} // namespace hamilton
