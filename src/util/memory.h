#pragma once
/// \file memory.h
/// Large allocations for frame planes and bricks: 2 MiB-aligned and advised to use
/// transparent huge pages (the kernel here is in `madvise` mode), so that the first
/// touch of a 124 MB 1920×1080 frame costs 62 page faults instead of 30 000.

#include <cstddef>
#include <utility>

namespace hamilton {

/// Half the machine's physical memory (8 GiB where it cannot be read): the default
/// limit of every memory guard (volume.memory_limit, frames, pictures).
std::size_t defaultMemoryLimitBytes();

/// At least `bytes` bytes, uninitialised; never null (throws std::bad_alloc).
void* allocateLarge(std::size_t bytes);
/// Frees memory from allocateLarge (nullptr is ignored).
void freeLarge(void* p) noexcept;

/// A block of allocateLarge's memory that remembers its size: move-only, freed with
/// it. Handed from one user to the next (the bricks of one frame's scene to the
/// next's), memory already touched is not faulted in again.
class LargeBuffer {
public:
    LargeBuffer() = default;
    explicit LargeBuffer(std::size_t bytes) : mData(allocateLarge(bytes)), mBytes(bytes) {}
    LargeBuffer(LargeBuffer&& o) noexcept : mData(std::exchange(o.mData, nullptr)), mBytes(std::exchange(o.mBytes, 0)) {}
    LargeBuffer& operator=(LargeBuffer&& o) noexcept
    {
        if (this != &o) {
            freeLarge(mData);
            mData = std::exchange(o.mData, nullptr);
            mBytes = std::exchange(o.mBytes, 0);
        }
        return *this;
    }
    LargeBuffer(const LargeBuffer&) = delete;
    LargeBuffer& operator=(const LargeBuffer&) = delete;
    ~LargeBuffer() { freeLarge(mData); }

    void* data() const { return mData; }
    std::size_t bytes() const { return mBytes; }

private:
    void* mData = nullptr;
    std::size_t mBytes = 0;
};

} // namespace hamilton
