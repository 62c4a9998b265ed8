#include "util/interrupt.h"

#include "util/atomic_file.h"
#include "util/process.h"

#include <atomic>
#include <string>
#include <unistd.h>

namespace hamilton {

namespace {
std::atomic<int> gSignal{0};
static_assert(std::atomic<int>::is_always_lock_free, "a signal handler may only touch lock-free atomics");

extern "C" void onStopSignal(int signal)
{
    // The request is read by SignalInterrupter, which the command line's batches
    // pass to their work.
    if (requestInterrupt(signal) != 0) {
        // A second signal: leave now, without temporaries or a child still writing
        // one (async-signal-safe calls only).
        stopAllChildren();
        removeAllTemporaries();
        static const char message[] = "\nhamilton: interrupted again; stopped at once\n";
        const ssize_t ignored = ::write(STDERR_FILENO, message, sizeof message - 1);
        (void)ignored;
        ::_exit(130);
    }
}
} // namespace

Interrupted::Interrupted(int signal)
    : Error(signal != 0 ? "interrupted by signal " + std::to_string(signal) : std::string("interrupted")),
      mSignal(signal)
{
}

int requestInterrupt(int signal) noexcept { return gSignal.exchange(signal); }

int interruptSignal() noexcept { return gSignal.load(std::memory_order_relaxed); }

void clearInterrupt() noexcept { gSignal.store(0); }

bool SignalInterrupter::wasInterrupted() const noexcept { return gSignal.load(std::memory_order_relaxed) != 0; }

int SignalInterrupter::signal() const noexcept { return gSignal.load(std::memory_order_relaxed); }

StopSignals::StopSignals(bool enabled) : mEnabled(enabled)
{
    clearInterrupt();
    if (!mEnabled) return;
    struct sigaction action {};
    action.sa_handler = onStopSignal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &mPreviousInt);
    sigaction(SIGTERM, &action, &mPreviousTerm);
}

StopSignals::~StopSignals()
{
    if (!mEnabled) return;
    sigaction(SIGINT, &mPreviousInt, nullptr);
    sigaction(SIGTERM, &mPreviousTerm, nullptr);
}

} // namespace hamilton
