// hamilton volume SCENE --output FILE.vdb [--frame N] [--set key=value]... [--half] [--threads N]
// Builds one frame's fractal volume and writes it as OpenVDB (fractal/volume.h does the work).

#include "commands.h"

#include "core/scene.h"
#include "util/parallel.h"
#include "util/process.h"
#include "util/progress.h"
#include "fractal/volume.h"

#include "arguments.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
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
    app.add_flag("--half", half, "store the grids as half floats (same as --set volume.half_float=true)");
    app.add_option("--threads", threads, "worker threads; 0: every core")->check(CLI::NonNegativeNumber);
    if (auto code = parseArguments(app, argc, argv, "volume")) return *code;

    const Scene scene = loadScene(scenePath, overrides);
    FrameParams params = evaluateFrame(scene, frame);
    if (half) params.volume.halfFloat = true;

    const ThreadLimit limit(threads);
    fractal::BuildOptions build;
    build.orbitTrap = fractal::orbitTrapFor(params.material); // the orbit_trap grid, when coloured by it
    fractal::Volume volume = fractal::buildVolume(params.fractal, params.volume, build);
    fractal::VdbMetadata meta;
    meta.fractal = params.fractal;
    meta.volume = params.volume;
    meta.frame = frame;
    const auto writeStart = std::chrono::steady_clock::now();
    fractal::writeVdb(output, volume, meta);
    const double writeSeconds = secondsSince(writeStart);

    const fractal::BuildStats& s = volume.stats;
    char line[256];
    std::snprintf(line, sizeof(line),
                  "hamilton: volume: frame %d: %zu active voxels, build %.2f s, write %.2f s, %.1f MiB -> %s\n",
                  frame, s.activeVoxels, s.seconds, writeSeconds, double(s.memoryBytes) / double(1 << 20),
                  std::filesystem::path(output).lexically_normal().c_str());
    std::cerr << line;
    keepUntilExit(std::make_shared<fractal::Volume>(std::move(volume))); // freed by the exit, at once
    return 0;
}

} // namespace hamilton::cli
