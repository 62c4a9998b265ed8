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
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>

namespace {

/// Asks glibc's malloc of the engine for transparent huge pages on its heap
/// (glibc ≥ 2.35 reads the tunable at start-up, so it is set before exec; older
/// ones ignore it; a GLIBC_TUNABLES that already names it is left alone). The
/// volume builder allocates some 100 MB in small leaf nodes, and on 4 KiB pages
/// the first build of a process paid ~28,000 page faults: with it ~10,000, and the
/// classic still at 1920×1080 builds in 0.25 s instead of 0.40 s. Pixels do not
/// depend on it.
void askForHugePages()
{
    constexpr const char* kTunable = "glibc.malloc.hugetlb=1";
    const char* current = std::getenv("GLIBC_TUNABLES");
    if (!current || !*current) {
        ::setenv("GLIBC_TUNABLES", kTunable, 1);
    } else if (!std::strstr(current, "glibc.malloc.hugetlb")) {
        ::setenv("GLIBC_TUNABLES", (std::string(current) + ":" + kTunable).c_str(), 1);
    }
}

/// Replaces this process by the engine; returns only when that fails.
int runInEngine(char** argv)
{
    std::string engine;
    try {
        engine = (std::filesystem::path(hamilton::selfExecutable()).parent_path() / "hamilton-engine").string();
    } catch (...) {
        return hamilton::cli::reportCurrentException();
    }
    askForHugePages();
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
