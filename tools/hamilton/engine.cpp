// hamilton-engine: the commands of `hamilton` that build volumes, render, mesh,
// compare and farm (commands.h). The `hamilton` front execs it with its own
// arguments; run directly it behaves the same (hamilton-engine render SCENE ...).

#include "commands.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

namespace {

/// Ends the engine with `code` without the static destructors: when a command
/// returns, its outputs are written, read back and renamed, its temporaries removed
/// and its own objects freed; what is left is the libraries' teardown (TBB's worker
/// threads, OpenVDB's and Embree's globals), which nothing after it needs and
/// which costs a still a measurable part of its time (docs/DESIGN.md §1). The
/// streams are flushed first. Sanitizer builds exit normally, for LeakSanitizer's
/// report.
[[noreturn]] void finish(int code)
{
    std::cout.flush();
    std::cerr.flush();
    std::fflush(nullptr);
#if defined(__SANITIZE_ADDRESS__)
    std::exit(code);
#else
    std::_Exit(code);
#endif
}

struct Runner {
    const char* name;
    int (*run)(int, char**);
};

const Runner kRunners[] = {
    {"render", hamilton::cli::runRender}, {"volume", hamilton::cli::runVolume},
    {"mesh", hamilton::cli::runMesh},     {"diff", hamilton::cli::runDiff},
    {"check", hamilton::cli::runCheck},   {"farm", hamilton::cli::runFarm},
    {"preview", hamilton::cli::runPreview},
};

} // namespace

int main(int argc, char** argv)
{
    using namespace hamilton::cli;
    if (const int code = answerWithoutCommand(argc, argv); code >= 0) return code;
    for (const Runner& r : kRunners) {
        if (std::strcmp(argv[1], r.name) != 0) continue;
        int code;
        try {
            code = r.run(argc - 1, argv + 1);
        } catch (...) {
            code = reportCurrentException();
        }
        finish(code);
    }
    return unknownCommand(argv[1]);
}
