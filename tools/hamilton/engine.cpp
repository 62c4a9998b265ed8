// hamilton-engine: the commands of `hamilton` that build volumes, render, mesh,
// compare and farm (commands.h). The `hamilton` front execs it with its own
// arguments; run directly it behaves the same (hamilton-engine render SCENE ...).

#include "commands.h"


#include <cstring>
#include <iostream>
#include <string>

namespace {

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
        try {
            return r.run(argc - 1, argv + 1);
        } catch (...) {
            return reportCurrentException();
        }
    }
    return unknownCommand(argv[1]);
}
