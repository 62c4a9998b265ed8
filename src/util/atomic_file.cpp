#include "util/atomic_file.h"

#include "util/error.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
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

AtomicOutput::AtomicOutput(std::string path) : mPath(std::move(path))
{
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

void AtomicOutput::commit()
{
    if (std::rename(mTemporary.c_str(), mPath.c_str()) != 0) {
        const std::string reason = std::strerror(errno);
        throw IoError("cannot rename '" + mTemporary + "' to '" + mPath + "': " + reason);
    }
    mCommitted = true;
    unregisterLive(mTemporary.c_str());
}

void removeAllTemporaries()
{
    for (auto& slot : gLive) {
        const char* path = slot.load();
        if (path) ::unlink(path);
    }
}

} // namespace hamilton
