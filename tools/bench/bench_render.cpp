// bench_render: the classic scene (tools/bench/scenes/classic.toml, the benchmark's
// own copy at issue 17's settings) rendered by Hamilton's volume path (512³ volume,
// shadows off and on), by OpenVDB's vdb_render on the same VDB (shadows off: it has
// none), by POV-Ray 3.7's julia_fractal (with its shadows; bench_povray.h writes its
// scene), and by our direct mode, at 640×480 and 1920×1080, 1 sample per pixel, in
// this process (the stages: no start-up, no EXR write; bench_commands times the whole
// command). Each time is the best of several runs (the build machine is shared);
// ratios are to ours at equal features.
//
//   build/bench/bench_render [--threads N] [--repeat R] [--quick] [--ours] [--keep DIR]
//
// --quick skips 1920×1080 for the slow peers (direct mode, POV-Ray); --ours times
// only our volume renders (profiling); --keep DIR keeps the files there.

#include "core/scene.h"
#include "util/parallel.h"
#include "fractal/volume.h"
#include "render/exr_output.h"
#include "render/renderer.h"

#include "bench_povray.h"
#include "bench_process.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

using namespace hamilton;

namespace {

/// A timing: wall-clock seconds and CPU seconds (best of the runs, each).
struct Timing {
    double wall = -1, cpu = -1;
};

double now()
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// The benchmark's classic scene at this size, with or without shadows.
FrameParams classicScene(int width, int height, bool shadows)
{
    const Scene scene = loadScene(HAMILTON_SOURCE_DIR "/tools/bench/scenes/classic.toml",
                                  {"render.width=" + std::to_string(width), "render.height=" + std::to_string(height),
                                   std::string("render.shadows=") + (shadows ? "true" : "false")});
    return evaluateFrame(scene, 1);
}

bool hasProgram(const char* path) { return access(path, X_OK) == 0; }

/// Best wall and CPU time of `repeat` runs of a command; negative when it fails.
Timing timeCommand(const std::vector<std::string>& args, int repeat)
{
    Timing best{1e30, 1e30};
    for (int i = 0; i < repeat; ++i) {
        const bench::ProcessRun r = bench::runTimed(args);
        if (r.status != 0) {
            std::fprintf(stderr, "bench_render: %s failed (%d): %s\n", args[0].c_str(), r.status, r.err.c_str());
            return {};
        }
        best.wall = std::min(best.wall, r.wall);
        best.cpu = std::min(best.cpu, r.cpu);
    }
    return best;
}

Timing timeOurs(const FrameParams& p, const fractal::Volume* vol, int repeat, render::RenderStats* stats,
                bool direct = false)
{
    Timing best{1e30, 1e30};
    render::RenderOptions options;
    options.direct = direct;
    // One framebuffer for all runs, as a batch keeps one for all frames (the first
    // run faults its pages in; the best run is a later one).
    render::Framebuffer fb;
    for (int i = 0; i < repeat; ++i) {
        const double t0 = now(), c0 = bench::cpuSeconds(RUSAGE_SELF);
        render::renderFrameInto(fb, p, vol, options);
        best.wall = std::min(best.wall, now() - t0);
        best.cpu = std::min(best.cpu, bench::cpuSeconds(RUSAGE_SELF) - c0);
    }
    if (stats) render::renderFrameInto(fb, p, vol, options, stats); // a separate, instrumented run
    return best;
}

void printRow(const char* what, int w, int h, const Timing& t, const Timing& ours)
{
    if (t.wall < 0) {
        std::printf("  %-50s %4dx%-4d  skipped\n", what, w, h);
        return;
    }
    std::printf("  %-50s %4dx%-4d %8.3f s wall (%5.2fx ours) %8.3f s CPU (%5.2fx ours)\n", what, w, h,
                t.wall, t.wall / ours.wall, t.cpu, t.cpu / ours.cpu);
}

} // namespace

int main(int argc, char** argv)
{
    int threads = 2, repeat = 3;
    bool quick = false, oursOnly = false; // --ours: only our volume renders (profiling)
    std::string keep;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--threads" && i + 1 < argc) threads = std::atoi(argv[++i]);
        else if (a == "--repeat" && i + 1 < argc) repeat = std::atoi(argv[++i]);
        else if (a == "--quick") quick = true;
        else if (a == "--ours") oursOnly = true;
        else if (a == "--keep" && i + 1 < argc) keep = argv[++i];
        else {
            std::fprintf(stderr, "usage: bench_render [--threads N] [--repeat R] [--quick] [--ours] [--keep DIR]\n");
            return 2;
        }
    }
    std::setvbuf(stdout, nullptr, _IOLBF, 0); // rows appear as they are measured
    const ThreadLimit limit(threads);
    const std::string dir = keep.empty() ? std::filesystem::temp_directory_path().string() +
                                               "/hamilton_bench_render_" + std::to_string(getpid())
                                         : keep;
    std::filesystem::create_directories(dir);

    openvdb::initialize();
    const FrameParams base = classicScene(640, 480, false);
    double t0 = now();
    const fractal::Volume vol = fractal::buildVolume(base.fractal, base.volume);
    std::printf("bench_render: %d threads; classic set, 512^3 volume built in %.2f s (%zu leaves)\n",
                threads, now() - t0, std::size_t(vol.surface->tree().leafCount()));
    const std::string vdbPath = dir + "/classic.vdb";
    fractal::writeVdb(vdbPath, vol, fractal::VdbMetadata{base.fractal, base.volume, 1});

    const int sizes[2][2] = {{640, 480}, {1920, 1080}};
    for (const auto& size : sizes) {
        const int w = size[0], h = size[1];
        const bool big = w > 1000;
        std::printf("\n%dx%d, 1 spp\n", w, h);
        render::RenderStats sOff, sOn;
        const Timing off = timeOurs(classicScene(w, h, false), &vol, repeat, &sOff);
        const Timing on = timeOurs(classicScene(w, h, true), &vol, repeat, &sOn);
        printRow("hamilton volume, shadows off", w, h, off, off);
        printRow("hamilton volume, hard shadows", w, h, on, on);
        for (const auto* s : {&sOff, &sOn}) {
            const double cpu = s->traversalSeconds + s->marchSeconds + s->shadeSeconds;
            std::printf("    %s: %.1f M primary rays/s; %zu hits, %zu shadow rays; setup %.3f s; "
                        "CPU: traversal %.0f%%, march %.0f%%, shade %.0f%% (%.3f CPU s); %zu boxes; "
                        "per ray: %.1f boxes, %.1f steps\n",
                        s == &sOff ? "off" : "on ", double(s->primaryRays) / s->wallSeconds * 1e-6,
                        s->hits, s->shadowRays, s->setupSeconds, 100 * s->traversalSeconds / cpu,
                        100 * s->marchSeconds / cpu, 100 * s->shadeSeconds / cpu, cpu, s->boxes,
                        double(s->boxVisits) / double(s->primaryRays + s->shadowRays),
                        double(s->marchSteps) / double(s->primaryRays + s->shadowRays));
        }

        if (oursOnly) continue;
        // vdb_render: its -fov is horizontal (aperture = film width).
        Timing vdb;
        if (hasProgram("/usr/bin/vdb_render")) {
            const double hfov = 2.0 * std::atan(std::tan(20.0 * M_PI / 180.0) * double(w) / h) * 180.0 / M_PI;
            char fov[32];
            std::snprintf(fov, sizeof fov, "%.4f", hfov);
            const std::vector<std::string> cmd = {"vdb_render", vdbPath, dir + "/vdb_render_" + std::to_string(w) + ".exr",
                                                  "-name", "surface", "-res", std::to_string(w) + "x" + std::to_string(h),
                                                  "-translate", "0,0,-3.2", "-lookat", "0,0,0", "-up", "0,1,0", "-fov",
                                                  fov, "-shader", "diffuse", "-cpus", std::to_string(threads),
                                                  "-compression", "zip"};
            vdb = timeCommand(cmd, repeat);
        } else {
            std::printf("  vdb_render not found (Debian libopenvdb-tools): skipped\n");
        }
        printRow("vdb_render (same VDB, diffuse, incl. file load)", w, h, vdb, off);

        Timing pov;
        const double precision = 200; // mean |Δ| vs 400 halves per doubling: 0.0036 (50), 0.0015 (100), 0.0007 (200)
        if (!(quick && big) && hasProgram("/usr/bin/povray")) {
            const std::string pov_path = dir + "/classic_" + std::to_string(w) + ".pov";
            std::ofstream(pov_path) << bench::povrayScene(classicScene(w, h, true), precision);
            const std::vector<std::string> cmd =
                bench::povrayCommand(pov_path, dir + "/pov_" + std::to_string(w) + ".png", w, h, threads);
            pov = timeCommand(cmd, repeat);
        } else if (!hasProgram("/usr/bin/povray")) {
            std::printf("  povray not found (Debian povray): skipped\n");
        }
        printRow("POV-Ray 3.7 julia_fractal, precision 200, shadows", w, h, pov, on);
        if (pov.wall > 0 && big) {
            // What of POV-Ray's time is its fixed start-up (parsing, its front end's
            // polling of the render threads): the same scene at 16x9.
            std::ofstream(dir + "/classic_tiny.pov") << bench::povrayScene(classicScene(16, 9, true), precision);
            const Timing tiny =
                timeCommand(bench::povrayCommand(dir + "/classic_tiny.pov", dir + "/pov_tiny.png", 16, 9, threads), repeat);
            std::printf("    POV-Ray's fixed cost (the same scene at 16x9): %.3f s wall, %.3f s CPU; "
                        "without it POV-Ray takes %.2fx ours\n",
                        tiny.wall, tiny.cpu, (pov.wall - tiny.wall) / on.wall);
        }

        Timing direct;
        if (!(quick && big)) direct = timeOurs(classicScene(w, h, true), nullptr, 1, nullptr, true);
        printRow("hamilton direct mode (analytic DE), shadows", w, h, direct, on);
        if (!keep.empty()) {
            render::writeExr(dir + "/hamilton_" + std::to_string(w) + ".exr",
                             render::renderFrame(classicScene(w, h, true), &vol), {}, 1);
        }
    }
    if (keep.empty()) std::filesystem::remove_all(dir);
    return 0;
}
