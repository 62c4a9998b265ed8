// bench_render: the classic scene (issue 4) rendered by Hamilton's volume path
// (512³ volume, shadows off and on), by OpenVDB's vdb_render on the same VDB (shadows
// off: it has none), by POV-Ray 3.7's julia_fractal (with its shadows), and by our
// direct mode, at 640×480 and 1920×1080, 1 sample per pixel. Each time is the best of
// several runs (the build machine is shared); ratios are to ours at equal features.
//
//   build/bench/bench_render [--threads N] [--repeat R] [--quick] [--keep DIR]
//
// --quick skips 1920×1080 for the slow peers (direct mode, POV-Ray).

#include "util/parallel.h"
#include "fractal/volume.h"
#include "render/renderer.h"

#include "bench_rusage.h"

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

FrameParams classicScene(int width, int height, bool shadows)
{
    FrameParams p; // the defaults are the classic scene (params.h)
    p.fractal.c = Quatd(-0.291, -0.399, 0.339, 0.437);
    p.fractal.slice = 0.0;
    p.fractal.maxIterations = 10;
    p.fractal.epsilon = 0.003;
    p.volume.voxelSize = 3.0 / 512.0;
    p.camera.position = {0, 0, -3.2};
    p.camera.lookAt = {0, 0, 0};
    p.camera.up = {0, 1, 0};
    p.camera.fov = 40.0;
    p.lights = {LightParams{}};
    p.lights[0].position = {3, 4, -5};
    p.render.width = width;
    p.render.height = height;
    p.render.samples = 1;
    p.render.shadows = shadows;
    p.render.ambientOcclusion = 0;
    return p;
}

bool hasProgram(const char* path) { return access(path, X_OK) == 0; }

/// Best wall and CPU time of `repeat` runs of a shell command; negative when it fails.
Timing timeCommand(const std::string& cmd, int repeat)
{
    Timing best{1e30, 1e30};
    for (int i = 0; i < repeat; ++i) {
        const double t0 = now(), c0 = bench::cpuSeconds(RUSAGE_CHILDREN);
        const int rc = std::system(cmd.c_str());
        const double t = now() - t0, c = bench::cpuSeconds(RUSAGE_CHILDREN) - c0;
        if (rc != 0) {
            std::fprintf(stderr, "bench_render: command failed (%d): %s\n", rc, cmd.c_str());
            return {};
        }
        best.wall = std::min(best.wall, t);
        best.cpu = std::min(best.cpu, c);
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

std::string povScene(int w, int h, double precision)
{
    // POV-Ray's camera is left-handed and its `angle` horizontal; `right -x*aspect`
    // mirrors it to Hamilton's view (world +x on the image's left).
    const double aspect = double(w) / double(h);
    const double hfov = 2.0 * std::atan(std::tan(20.0 * M_PI / 180.0) * aspect) * 180.0 / M_PI;
    char buf[2048];
    std::snprintf(buf, sizeof buf,
                  "#version 3.7;\n"
                  "global_settings { assumed_gamma 1.0 }\n"
                  "camera { perspective location <0,0,-3.2> look_at <0,0,0> up y right -x*%.6f angle %.6f }\n"
                  "light_source { <3,4,-5> color rgb 1 }\n"
                  "background { color rgb 0 }\n"
                  "julia_fractal { <-0.291,-0.399,0.339,0.437> quaternion sqr max_iteration 10 "
                  "precision %g slice <0,0,0,1>, 0\n"
                  "  pigment { color rgb <0.9,0.6,0.3> } finish { ambient 0.1 diffuse 0.8 specular 0.3 } }\n",
                  aspect, hfov, precision);
    return buf;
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
            char cmd[1024];
            std::snprintf(cmd, sizeof cmd,
                          "vdb_render %s %s/vdb_render_%d.exr -name surface -res %dx%d -translate 0,0,-3.2 "
                          "-lookat 0,0,0 -up 0,1,0 -fov %.4f -shader diffuse -cpus %d -compression zip",
                          vdbPath.c_str(), dir.c_str(), w, w, h, hfov, threads);
            vdb = timeCommand(cmd, repeat);
        } else {
            std::printf("  vdb_render not found (Debian libopenvdb-tools): skipped\n");
        }
        printRow("vdb_render (same VDB, diffuse, incl. file load)", w, h, vdb, off);

        Timing pov;
        const double precision = 200; // mean |Δ| vs 400 halves per doubling: 0.0036 (50), 0.0015 (100), 0.0007 (200)
        if (!(quick && big) && hasProgram("/usr/bin/povray")) {
            const std::string pov_path = dir + "/classic_" + std::to_string(w) + ".pov";
            std::ofstream(pov_path) << povScene(w, h, precision);
            char cmd[1024];
            std::snprintf(cmd, sizeof cmd,
                          "povray +I%s +O%s/pov_%d.png +W%d +H%d -A +WT%d -D -V -GA +FN >/dev/null 2>&1",
                          pov_path.c_str(), dir.c_str(), w, w, h, threads);
            pov = timeCommand(cmd, repeat);
        } else if (!hasProgram("/usr/bin/povray")) {
            std::printf("  povray not found (Debian povray): skipped\n");
        }
        printRow("POV-Ray 3.7 julia_fractal, precision 200, shadows", w, h, pov, on);
        if (pov.wall > 0 && big) {
            // What of POV-Ray's time is its fixed start-up (parsing, its front end's
            // polling of the render threads): the same scene at 16x9.
            std::ofstream(dir + "/classic_tiny.pov") << povScene(16, 9, precision);
            char cmd[1024];
            std::snprintf(cmd, sizeof cmd,
                          "povray +I%s/classic_tiny.pov +O%s/pov_tiny.png +W16 +H9 -A +WT%d -D -V -GA +FN "
                          ">/dev/null 2>&1",
                          dir.c_str(), dir.c_str(), threads);
            const Timing tiny = timeCommand(cmd, repeat);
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
