#pragma once
/// \file process.h
/// Running another program (sinfo, squeue, sbatch) without a shell and reading
/// what it printed, and finding the running program itself.

#include <string>
#include <vector>

namespace hamilton {

/// What a finished child process returned.
struct ProgramResult {
    int status = -1;       ///< exit code; 128 + signal when killed
    std::string out, err;  ///< everything it wrote to stdout and stderr
};

/// Runs `args` (args[0] looked up in PATH) without a shell, stdin from /dev/null,
/// and waits for it, capturing stdout and stderr. Throws IoError "cannot run
/// PROGRAM: REASON" when it cannot be started (not installed, say).
ProgramResult runProgram(const std::vector<std::string>& args);

/// The absolute path of the running executable (/proc/self/exe). Throws IoError.
std::string selfExecutable();

/// The `hamilton` command to name in scripts and messages: the running executable,
/// or, when that is the engine (`hamilton-engine`, which the `hamilton` front
/// hands its heavy commands to), the `hamilton` beside it. Throws IoError.
std::string commandExecutable();

} // namespace hamilton
