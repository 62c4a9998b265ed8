// hamilton: one command, several subcommands (as oiiotool or git). No algorithms
// live here: each subcommand parses its arguments and calls the libraries.
//
// This is the front (commands.h): it answers --help, --version and `check` itself
// and execs `hamilton-engine`, beside this executable, for every other command,
// with the same arguments. exec keeps the process: its pid, signals, exit code
// and standard streams are the command's, as if the front had run it.

#include "commands.h"

#include "util/error.h"
#include "util/process.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>

namespace {

/// Replaces this process by the engine; returns only when that fails.
int runInEngine(char** argv)
{
    std::string engine;
    try {
        engine = (std::filesystem::path(hamilton::selfExecutable()).parent_path() / "hamilton-engine").string();
    } catch (...) {
        return hamilton::cli::reportCurrentException();
    }
    ::execv(engine.c_str(), argv);
    const int error = errno;
    std::cerr << "hamilton: cannot run " << argv[1] << ": " << engine << ": " << std::strerror(error)
              << (error == ENOENT ? " (hamilton-engine must lie beside hamilton; rebuild or reinstall)" : "")
              << "\n";
    return 70;
}

} // namespace

int main(int argc, char** argv)
{
    using namespace hamilton::cli;
    if (const int code = answerWithoutCommand(argc, argv); code >= 0) return code;
    const CommandInfo* command = findCommand(argv[1]);
    if (!command) return unknownCommand(argv[1]);
    if (!command->inFront) return runInEngine(argv);
    try {
        return runCheck(argc - 1, argv + 1);
    } catch (...) {
        return reportCurrentException();
    }
}
