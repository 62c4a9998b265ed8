#include "render/memory.h"

#include <sys/mman.h>

#include <cstdlib>
#include <mutex>
#include <new>
#include <unordered_map>
#include <vector>

namespace hamilton::render {

namespace {
constexpr std::size_t kHugePage = std::size_t(2) << 20;

/// Freed huge-page blocks kept for the next frame: a batch (or a benchmark) builds
/// the same-sized bricks and planes every frame, and a fresh block costs a page
/// fault and the kernel's zeroing of every 2 MiB page (~15 ms for 30 MB here).
/// At most kCacheBlocks blocks, kCacheBytes in all; a request takes the smallest
/// block that holds it if that block is at most twice its size.
constexpr std::size_t kCacheBlocks = 4;
constexpr std::size_t kCacheBytes = std::size_t(512) << 20;

struct BlockCache {
    std::mutex mutex;
    std::unordered_map<void*, std::size_t> live; ///< huge-page blocks handed out, by size
    std::vector<std::pair<void*, std::size_t>> free;
    std::size_t freeBytes = 0;
};

BlockCache& cache()
{
    static BlockCache* c = new BlockCache; // never destroyed: freeLarge may run at exit
    return *c;
}
} // namespace

void* allocateLarge(std::size_t bytes)
{
    if (bytes < kHugePage) {
        void* p = std::malloc(bytes ? bytes : 1);
        if (!p) throw std::bad_alloc();
        return p;
    }
    const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    BlockCache& c = cache();
    {
        const std::lock_guard<std::mutex> lock(c.mutex);
        auto best = c.free.end();
        for (auto it = c.free.begin(); it != c.free.end(); ++it)
            if (it->second >= rounded && it->second <= 2 * rounded &&
                (best == c.free.end() || it->second < best->second))
                best = it;
        if (best != c.free.end()) {
            void* p = best->first;
            c.live.emplace(p, best->second);
            c.freeBytes -= best->second;
            c.free.erase(best);
            return p;
        }
    }
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (!p) throw std::bad_alloc();
    madvise(p, rounded, MADV_HUGEPAGE); // advice only: failure is harmless
    const std::lock_guard<std::mutex> lock(c.mutex);
    c.live.emplace(p, rounded);
    return p;
}

void freeLarge(void* p) noexcept
{
    if (!p) return;
    BlockCache& c = cache();
    std::size_t size = 0;
    {
        const std::lock_guard<std::mutex> lock(c.mutex);
        const auto it = c.live.find(p);
        if (it == c.live.end()) {
            std::free(p); // a small block from malloc
            return;
        }
        size = it->second;
        c.live.erase(it);
        if (size <= kCacheBytes) {
            // Make room: drop the oldest blocks beyond the count or byte limits.
            while (!c.free.empty() && (c.free.size() >= kCacheBlocks || c.freeBytes + size > kCacheBytes)) {
                std::free(c.free.front().first);
                c.freeBytes -= c.free.front().second;
                c.free.erase(c.free.begin());
            }
            c.free.emplace_back(p, size);
            c.freeBytes += size;
            return;
        }
    }
    std::free(p);
}

} // namespace hamilton::render
