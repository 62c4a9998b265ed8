#pragma once
/// \file process.h
/// Running another program (sinfo, squeue, sbatch) without a shell and reading
/// what it printed, finding the running program itself, and leaving memory to the
/// process's exit.

#include <memory>
#include <string>
#include <vector>

namespace hamilton {

class Interrupter;

/// What a finished child process returned.
struct ProgramResult {
    int status = -1;       ///< exit code; 128 + signal when killed
    std::string out, err;  ///< everything it wrote to stdout and stderr
};

/// Runs `args` (args[0] looked up in PATH) without a shell, stdin from /dev/null,
/// and waits for it, capturing stdout and stderr. Throws IoError "cannot run
/// PROGRAM: REASON" when it cannot be started (not installed, say).
ProgramResult runProgram(const std::vector<std::string>& args);

/// runProgram, asking `interrupter` while the child runs, at least every 50 ms:
/// when it says stop, the child is sent SIGTERM (SIGKILL if it is still there 2 s
/// later), waited for, and Interrupted is thrown, so that no child outlives the
/// stop and nothing it writes appears after it. A child that ends while a stop is
/// pending (a terminal's Ctrl-C reaches the whole process group) also throws
/// Interrupted, whatever it returned. While it runs the child is registered for
/// stopAllChildren().
ProgramResult runStoppableProgram(const std::vector<std::string>& args, const Interrupter& interrupter);

/// Sends SIGKILL to every child that runProgram or runStoppableProgram runs now (for a signal
/// handler that ends the process at once: no child is left behind writing;
/// async-signal-safe: kill(2) only).
void stopAllChildren() noexcept;

/// The absolute path of the running executable (/proc/self/exe). Throws IoError.
std::string selfExecutable();

/// The `hamilton` command to name in scripts and messages: the running executable,
/// or, when that is the engine (`hamilton-engine`, which the `hamilton` front
/// hands its heavy commands to), the `hamilton` beside it. Throws IoError.
std::string commandExecutable();

/// Keeps `memory` until the process exits and never frees it: for what a command
/// still holds when it is done, which the exit gives back at once: freeing a 512³
/// volume node by node (some 40,000 leaves) takes one thread milliseconds after the
/// last frame (measured in docs/DESIGN.md §7). What is kept stays
/// reachable (from a static list), so leak checkers do not report it. Only for a
/// process that is about to end: nothing kept here is given back before the exit.
void keepUntilExit(std::shared_ptr<const void> memory);

} // namespace hamilton
