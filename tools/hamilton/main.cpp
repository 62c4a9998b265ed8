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

/// Asks glibc's malloc of the engine for transparent huge pages on its heaps
/// (glibc >= 2.35 reads the tunables at start-up, so they are set before exec;
/// older ones ignore them; a tunable that GLIBC_TUNABLES already names is left as
/// the user set it). Pixels do not depend on them. The volume builder allocates its
/// 2 KiB leaf buffers on the TBB threads' malloc arenas, and on a virtual machine a
/// 4 KiB page fault costs several times more per byte than a 2 MiB one:
/// - hugetlb=1: the heaps are advised for huge pages;
/// - top_pad=64 MiB: each extension of a heap asks for 64 MiB more than it needs,
///   so a thread arena's heap is made readable and advised whole (64 MiB, its
///   maximum) instead of growing a page at a time, which huge pages did not reach.
/// The page faults and seconds each saves, and the commands that measure them:
/// docs/DESIGN.md §1 (the rule on the two programs of the command).
void askForHugePages()
{
    const char* const kTunables[] = {"glibc.malloc.hugetlb=1", "glibc.malloc.top_pad=67108864"};
    const char* current = std::getenv("GLIBC_TUNABLES");
    std::string tunables = current ? current : "";
    for (const char* t : kTunables) {
        const std::string name(t, std::strchr(t, '=') + 1); // "glibc.malloc.x="
        if (tunables.find(name) != std::string::npos) continue;
        tunables += (tunables.empty() ? "" : ":") + std::string(t);
    }
    ::setenv("GLIBC_TUNABLES", tunables.c_str(), 1);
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
