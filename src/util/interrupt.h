#pragma once
/// \file interrupt.h
/// Stopping long work at once: a signal handler (the batch's, for SIGINT and
/// SIGTERM) requests an interrupt; the volume builder's and the renderer's
/// parallel loops poll it between blocks, leaves and tiles and throw
/// Interrupted, which TBB carries out of the loop (cancelling the rest) to the
/// batch, which stops between frames. So Ctrl-C during a long frame stops
/// within a block's time (milliseconds), not after the frame, as OpenVDB's
/// tools take an interrupter.

#include "util/error.h"

#include <csignal>

namespace hamilton {

/// Thrown by checkInterrupt() when an interrupt was requested.
class Interrupted : public Error {
public:
    explicit Interrupted(int signal);
    int signal() const { return mSignal; }

private:
    int mSignal;
};

/// Requests an interrupt by `signal` and returns the signal of an earlier
/// request, or 0. Async-signal-safe (one atomic exchange).
int requestInterrupt(int signal) noexcept;

/// The signal of the pending request, or 0.
int interruptSignal() noexcept;

/// Forgets the request (a new batch starts uninterrupted).
void clearInterrupt() noexcept;

/// Throws Interrupted when an interrupt was requested; one relaxed atomic load
/// otherwise, cheap enough for every block, leaf and tile.
void checkInterrupt();

/// SIGINT and SIGTERM request an interrupt while this object lives (the previous
/// handlers come back after it); a second signal removes every temporary of
/// util/atomic_file.h and exits 130 at once. Forgets an earlier request when
/// made. The batch and `hamilton mesh` hold one for their run.
class StopSignals {
public:
    explicit StopSignals(bool enabled = true);
    ~StopSignals();
    StopSignals(const StopSignals&) = delete;
    StopSignals& operator=(const StopSignals&) = delete;

private:
    bool mEnabled;
    struct sigaction mPreviousInt {};
    struct sigaction mPreviousTerm {};
};

} // namespace hamilton
