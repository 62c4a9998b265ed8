#pragma once
/// \file interrupt.h
/// Stopping long work at once, as OpenVDB's tools do: the work takes an
/// Interrupter and asks it `wasInterrupted()` between blocks, leaves and tiles
/// (checkInterrupt throws Interrupted, which TBB carries out of the parallel loop,
/// cancelling the rest, to the caller). The caller decides what stops a job:
/// - NullInterrupter: nothing (the default of every library call);
/// - StopFlag: its owner's stop(), from any thread (a test, a server's cancel): it
///   stops that one job and no other;
/// - SignalInterrupter: SIGINT or SIGTERM while a StopSignals is installed (the
///   command line's batches). Only this one reads the process-wide request a
///   signal handler can set.
/// So Ctrl-C during a long frame stops within a block's time (milliseconds).

#include "util/error.h"

#include <atomic>
#include <csignal>

namespace hamilton {

/// Thrown by checkInterrupt() when the work's interrupter says stop. `signal()` is
/// the signal that asked (SIGINT, SIGTERM), or 0 when no signal did (a StopFlag).
class Interrupted : public Error {
public:
    explicit Interrupted(int signal);
    int signal() const { return mSignal; }

private:
    int mSignal;
};

/// Asked by long work whether to stop. Implementations are thread-safe and cheap
/// (one atomic load): they are asked once per block, leaf or tile.
class Interrupter {
public:
    virtual ~Interrupter() = default;
    virtual bool wasInterrupted() const noexcept = 0;
    /// The signal that asked, or 0 (Interrupted::signal).
    virtual int signal() const noexcept { return 0; }
};

/// Never stops.
class NullInterrupter final : public Interrupter {
public:
    bool wasInterrupted() const noexcept override { return false; }
};

/// Stops once stop() was called (from any thread).
class StopFlag final : public Interrupter {
public:
    void stop() noexcept { mStopped.store(true, std::memory_order_relaxed); }
    bool wasInterrupted() const noexcept override { return mStopped.load(std::memory_order_relaxed); }

private:
    std::atomic<bool> mStopped{false};
};

/// Stops once SIGINT or SIGTERM arrived while a StopSignals was installed (or
/// requestInterrupt was called).
class SignalInterrupter final : public Interrupter {
public:
    bool wasInterrupted() const noexcept override;
    int signal() const noexcept override;
};

/// Throws Interrupted when `interrupter` (may be null: never) says stop.
inline void checkInterrupt(const Interrupter* interrupter)
{
    if (interrupter && interrupter->wasInterrupted()) throw Interrupted(interrupter->signal());
}

/// Records a stop request by `signal` (what the signal handler does) and returns
/// the signal of an earlier request, or 0. Async-signal-safe (one atomic exchange).
int requestInterrupt(int signal) noexcept;

/// The signal of the pending request, or 0 (what SignalInterrupter reads).
int interruptSignal() noexcept;

/// Forgets the request (a new batch starts uninterrupted).
void clearInterrupt() noexcept;

/// SIGINT and SIGTERM request an interrupt while this object lives (the previous
/// handlers come back after it); a second signal kills the children runProgram
/// runs (util/process.h), removes every temporary of util/atomic_file.h and exits
/// 130 at once. Forgets an earlier request when
/// made. The command line's batches hold one for their run.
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
