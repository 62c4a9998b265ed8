#include "util/memory.h"

#include <unistd.h>

#include <sys/mman.h>

#include <cstdlib>
#include <new>

namespace hamilton {

namespace {
constexpr std::size_t kHugePage = std::size_t(2) << 20;
}

std::size_t defaultMemoryLimitBytes()
{
    const long pages = sysconf(_SC_PHYS_PAGES);
    const long pageSize = sysconf(_SC_PAGE_SIZE);
    if (pages <= 0 || pageSize <= 0) return std::size_t(8) << 30; // unknown: assume 16 GiB of RAM
    return std::size_t(pages) * std::size_t(pageSize) / 2;
}

void* allocateLarge(std::size_t bytes)
{
    if (bytes < kHugePage) {
        void* p = std::malloc(bytes ? bytes : 1);
        if (!p) throw std::bad_alloc();
        return p;
    }
    const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (!p) throw std::bad_alloc();
    madvise(p, rounded, MADV_HUGEPAGE); // advice only: failure is harmless
    return p;
}

void freeLarge(void* p) noexcept { std::free(p); }

} // namespace hamilton
