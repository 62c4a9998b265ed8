#pragma once
/// \file memory.h
/// Large allocations for frame planes and bricks: 2 MiB-aligned and advised to use
/// transparent huge pages (the kernel here is in `madvise` mode), so that the first
/// touch of a 124 MB 1920×1080 frame costs 62 page faults instead of 30 000.

#include <cstddef>

namespace hamilton {

/// At least `bytes` bytes, uninitialised; never null (throws std::bad_alloc).
void* allocateLarge(std::size_t bytes);
/// Frees memory from allocateLarge (nullptr is ignored).
void freeLarge(void* p) noexcept;

} // namespace hamilton
