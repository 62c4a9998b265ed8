#include "util/interrupt.h"

#include <atomic>
#include <string>

namespace hamilton {

namespace {
std::atomic<int> gSignal{0};
static_assert(std::atomic<int>::is_always_lock_free, "a signal handler may only touch lock-free atomics");
} // namespace

Interrupted::Interrupted(int signal) : Error("interrupted by signal " + std::to_string(signal)), mSignal(signal) {}

int requestInterrupt(int signal) noexcept { return gSignal.exchange(signal); }

int interruptSignal() noexcept { return gSignal.load(std::memory_order_relaxed); }

void clearInterrupt() noexcept { gSignal.store(0); }

void checkInterrupt()
{
    if (const int signal = gSignal.load(std::memory_order_relaxed)) throw Interrupted(signal);
}

} // namespace hamilton
