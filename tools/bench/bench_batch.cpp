// bench_batch: the batch renderer, in this process, on tools/bench/scenes/slice-sweep.toml
// (the benchmark's own copy at issue 17's settings: w from -0.6 to 0.6, 1280x720,
// 1 sample per pixel, hard shadows, refine off, every layer, a 512^3 volume rebuilt
// every frame), 120 frames: total wall time, time per stage (build, render, write),
// peak memory; then the same sweep rendered by POV-Ray's julia_fractal on the first
// frames, measured in the same run: animated with its own clock, as POV-Ray users
// render a sequence (one invocation, +KFI/+KFF frames, +KI/+KF the slice at the first
// and last frame, which the scene's linear track matches exactly), +WT THREADS, no
// anti-aliasing, same camera, light and material (bench_povray.h); at precision 200
// (bench_render's converged precision) and at 15 (POV-Ray's sample scenes' value,
// visibly coarser). Per frame is the invocation's wall time over its frames; our side
// is the same first frames. bench_commands times the whole `hamilton render` process.
//
//   build/bench/bench_batch [--frames 1-120] [--povray-frames 10] [--threads 2]
//                           [--overlap off|on|both] [--overlap-repeat 3] [--set key=value]...
//
// --overlap both first compares the batch writing frame N while frame N+1 builds
// (batch::BatchOptions::overlapWrites, off by default) with writing in turn: alternating
// runs, best of --overlap-repeat each, seconds per frame and their ratio.
//
// Targets (2 cores): < 0.4 s per frame on average including the volume rebuild, and
// at least 3.5x faster per frame than POV-Ray with every layer (issue 17; ≥ 5x is the
// target for RGBA + Z only, what POV-Ray writes: --set 'output.layers=["rgba","z"]').

#include "util/frames.h"
#include "core/scene.h"
#include "util/parallel.h"
#include "batch/batch.h"

#include "bench_povray.h"
#include "bench_process.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <unistd.h>
#include <vector>

using namespace hamilton;
namespace fs = std::filesystem;

namespace {

struct Options {
    std::string frames = "1-120";
    int povrayFrames = 10;
    int threads = 2;
    std::string overlap = "off"; ///< batch::BatchOptions::overlapWrites: on, off (the default), or both (compared)
    int overlapRepeat = 3;      ///< with --overlap both: runs of each, alternating
    std::vector<std::string> overrides;
};

[[noreturn]] void usage(const char* message)
{
    std::fprintf(stderr,
                 "bench_batch: %s\nusage: bench_batch [--frames 1-120] [--povray-frames 10] [--threads 2] "
                 "[--overlap off|on|both] [--overlap-repeat 3] [--set key=value]...\n",
                 message);
    std::exit(2);
}

Options parseArguments(int argc, char** argv)
{
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--help" || a == "-h") usage("renders tools/bench/scenes/slice-sweep.toml and compares with POV-Ray");
        if (i + 1 >= argc) usage(("missing value after " + a).c_str());
        const std::string v = argv[++i];
        if (a == "--frames") o.frames = v;
        else if (a == "--povray-frames") o.povrayFrames = std::atoi(v.c_str());
        else if (a == "--threads") o.threads = std::atoi(v.c_str());
        else if (a == "--set") o.overrides.push_back(v);
        else if (a == "--overlap" && (v == "on" || v == "off" || v == "both")) o.overlap = v;
        else if (a == "--overlap-repeat") o.overlapRepeat = std::max(1, std::atoi(v.c_str()));
        else usage(("unknown option " + a).c_str());
    }
    return o;
}

} // namespace

int main(int argc, char** argv)
{
    const Options o = parseArguments(argc, argv);
    std::vector<std::string> overrides = o.overrides;
    const fs::path out = fs::temp_directory_path() / ("hamilton-bench-batch-" + std::to_string(getpid()));
    overrides.push_back("output.image=\"" + (out / "hamilton/julia.####.exr").string() + "\"");

    try {
        const Scene scene = loadScene(HAMILTON_SOURCE_DIR "/tools/bench/scenes/slice-sweep.toml", overrides);
        const std::vector<int> frames = parseFrameList(o.frames);
        const FrameParams first = evaluateFrame(scene, frames.front());
        const double voxels = (first.volume.boundsMax.x - first.volume.boundsMin.x) / first.volume.voxelSize;
        std::printf("bench_batch: tools/bench/scenes/slice-sweep.toml, %dx%d, %d spp, %.0f^3 volume, frames %s (%zu), "
                    "%d threads\n",
                    first.render.width, first.render.height, first.render.samples, voxels, o.frames.c_str(),
                    frames.size(), o.threads);
        std::fflush(stdout);

        double load = 0;
        getloadavg(&load, 1);
        // --- Hamilton -------------------------------------------------------------
        const auto runBatch = [&](bool overlap) {
            const ThreadLimit limit(o.threads);
            batch::BatchOptions options;
            options.frames = frames;
            options.interactive = false;
            options.progress = false;
            options.overlapWrites = overlap;
            return batch::renderBatch(scene, options);
        };
        if (o.overlap == "both") {
            // Writing frame N while N+1 builds, against writing in turn: alternating
            // runs in this process (the first run of each pays the page faults).
            std::vector<double> off, on;
            for (int i = 0; i < o.overlapRepeat; ++i) {
                off.push_back(runBatch(false).totalSeconds);
                on.push_back(runBatch(true).totalSeconds);
                std::printf("  run %d: writes in turn %.3f s/frame, overlapped %.3f s/frame (load %s)\n", i + 1,
                            off.back() / double(frames.size()), on.back() / double(frames.size()),
                            bench::loadAverage().c_str());
            }
            const double bestOff = *std::min_element(off.begin(), off.end());
            const double bestOn = *std::min_element(on.begin(), on.end());
            std::printf("overlap, best of %d: in turn %.3f s/frame (%.2f frames/s), overlapped %.3f s/frame "
                        "(%.2f frames/s): %.3fx\n",
                        o.overlapRepeat, bestOff / double(frames.size()), double(frames.size()) / bestOff,
                        bestOn / double(frames.size()), double(frames.size()) / bestOn, bestOff / bestOn);
        }
        const batch::BatchSummary s = runBatch(o.overlap != "off");
        const double rss = bench::peakRssMiB();
        const double perFrame = s.totalSeconds / s.rendered;
        std::printf("hamilton: %d frames in %.2f s = %.3f s/frame; build %.2f s (%.3f s/frame, %d volumes), "
                    "render %.2f s (%.3f s/frame), write %.2f s (%.3f s/frame); peak RSS %.0f MiB\n",
                    s.rendered, s.totalSeconds, perFrame, s.buildSeconds, s.buildSeconds / s.rendered,
                    s.volumeBuilds, s.renderSeconds, s.renderSeconds / s.rendered, s.writeSeconds,
                    s.writeSeconds / s.rendered, rss);
        std::printf("hamilton CPU (all threads): build %.3f s/frame, render %.3f s/frame, write %.3f s/frame, "
                    "total %.3f s/frame\n",
                    s.buildCpuSeconds / s.rendered, s.renderCpuSeconds / s.rendered, s.writeCpuSeconds / s.rendered,
                    (s.buildCpuSeconds + s.renderCpuSeconds + s.writeCpuSeconds) / s.rendered);
        std::printf("machine load average at start: %.2f on %ld cores\n", load, sysconf(_SC_NPROCESSORS_ONLN));
        std::fflush(stdout);

        // --- POV-Ray on the first frames -------------------------------------------
        const int povFrames = std::min<int>(o.povrayFrames, int(frames.size()));
        std::map<int, double> hamiltonSeconds(s.frameSeconds.begin(), s.frameSeconds.end());
        double povTotal = 0, hamiltonTotal = 0;
        bool povOk = povFrames > 0;
        if (povFrames > 0 && !bench::isInstalled("povray")) {
            std::printf("povray: not installed; comparison skipped\n");
            povOk = false;
        }
        // Our time over the same first frames (the first includes the process's warm-up,
        // as POV-Ray's invocation includes its start-up).
        for (int i = 0; i < povFrames; ++i) hamiltonTotal += hamiltonSeconds[frames[size_t(i)]];
        // POV-Ray's clock runs linearly from +KI at +KFI to +KF at +KFF: the scene's
        // slice must too on these frames, so that both render the same sweep.
        bench::PovrayAnimation animation;
        const std::vector<int> povList(frames.begin(), frames.begin() + std::max(povFrames, 0));
        if (povOk && !bench::povrayClock(scene, povList, animation)) {
            std::printf("povray: frames %d-%d are not consecutive with a linear slice; comparison skipped\n",
                        povList.front(), povList.back());
            povOk = false;
        }
        double povPerFrame = 0;
        if (povOk) {
            fs::create_directories(out / "povray");
            std::printf("POV-Ray 3.7, frames %d-%d in one animated invocation (+WT%d, no AA):\n", frames[0],
                        frames[size_t(povFrames - 1)], o.threads);
            for (const double precision : {200.0, 15.0}) {
                const std::string pov = (out / "povray/julia.pov").string();
                std::ofstream(pov) << bench::povrayScene(first, precision, true);
                const bench::ProcessRun run =
                    bench::runTimed(bench::povrayCommand(pov, (out / "povray/julia.png").string(), first.render.width,
                                                         first.render.height, o.threads, &animation));
                const int rc = run.status;
                const double seconds = run.wall;
                if (rc != 0) {
                    std::printf("povray failed (exit %d)\n", rc);
                    povOk = false;
                    break;
                }
                const double cpu = run.cpu / povFrames;
                const double povFrame = seconds / povFrames;
                if (precision == 200.0) povPerFrame = povFrame;
                std::printf("  precision %3.0f: %.2f s = %.3f s/frame (%.3f CPU s/frame); hamilton %.3f s/frame on "
                            "the same frames: %.2fx faster\n",
                            precision, seconds, povFrame, cpu, hamiltonTotal / povFrames,
                            povFrame / (hamiltonTotal / povFrames));
                std::fflush(stdout);
            }
            povTotal = povPerFrame * povFrames;
        }
        char ratio[64] = "";
        if (povOk) std::snprintf(ratio, sizeof ratio, " (%.2fx at precision 200)", povTotal / hamiltonTotal);
        std::printf("target < 0.4 s/frame: %s (%.3f); target >= 3.5x POV-Ray (every layer): %s%s\n",
                    perFrame < 0.4 ? "met" : "missed", perFrame,
                    povOk ? (povTotal / hamiltonTotal >= 3.5 ? "met" : "missed") : "not measured", ratio);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_batch: %s\n", e.what());
        fs::remove_all(out);
        return 1;
    }
    fs::remove_all(out);
    return 0;
}
