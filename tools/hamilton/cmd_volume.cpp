// hamilton volume SCENE --output FILE.vdb [--frame N] [--set key=value]... [--half] [--threads N]
// Builds one frame's fractal volume and writes it as OpenVDB: parses, then
// batch::volumeBatch (batch/batch.h) does the work.

#include "commands.h"

#include "batch/batch.h"
#include "core/scene.h"
#include "util/parallel.h"

#include "arguments.h"

#include <iostream>

namespace hamilton::cli {

int runVolume(int argc, char** argv)
{
    std::string scenePath, output;
    std::vector<std::string> overrides;
    int frame = 1, threads = 0;
    bool half = false;
    CLI::App app("Build one frame's volume (level set 'surface', fog 'density', smooth escape count "
                 "'iterations') and write it as an OpenVDB file.",
                 "hamilton volume");
    app.add_option("SCENE", scenePath, "the scene file (TOML)")->required();
    app.add_option("--output", output, "the .vdb file to write")->required();
    app.add_option("--frame", frame, "the frame whose parameters to use (default 1)");
    app.add_option("--set", overrides, "override a scene parameter, key=value (repeatable)")
        ->allow_extra_args(false);
    app.add_flag("--half", half, "store the surface grid as half floats too (the others always are; same as --set volume.half_float=true)");
    app.add_option("--threads", threads, "worker threads; 0: every core")->check(CLI::NonNegativeNumber);
    if (auto code = parseArguments(app, argc, argv, "volume")) return *code;

    const Scene scene = loadScene(scenePath, overrides);
    batch::BatchOptions options;
    options.frames = {frame};
    options.progress = false; // one line, the volume's own
    options.processEndsAfter = true; // the volume goes with the exit, at once
    const ThreadLimit limit(threads);
    const batch::BatchSummary summary = batch::volumeBatch(scene, output, half, options);
    if (summary.interrupted) {
        std::cerr << "hamilton: interrupted; temporary files removed\n";
        return 130;
    }
    return 0;
}

} // namespace hamilton::cli
