// bench_batch: the batch renderer on scenes/slice-sweep.toml (w from -0.6 to 0.6) at
// 1280x720, 1 sample per pixel, a 512^3 volume rebuilt every frame, 120 frames:
// total wall time, time per stage (build, render, write), peak memory; then the same
// sweep rendered by POV-Ray's julia_fractal on the first frames, measured in the same
// run: animated with its own clock, as POV-Ray users render a sequence (one
// invocation, +KFI/+KFF frames, +KI/+KF the slice at the first and last frame, which
// the scene's linear track matches exactly), +WT THREADS, no anti-aliasing, same
// camera, light and material; at precision 200 (bench_render's converged precision)
// and at 15 (POV-Ray's sample scenes' value, visibly coarser). Per frame is the
// invocation's wall time over its frames; our side is the same first frames.
//
//   build/bench/bench_batch [--frames 1-120] [--povray-frames 10] [--threads 2]
//                           [--set key=value]...
//
// Targets (2 cores): < 0.4 s per frame on average including the volume rebuild, and
// at least 5x faster per frame than POV-Ray.

#include "util/frames.h"
#include "core/scene.h"
#include "util/parallel.h"
#include "batch/batch.h"

#include "bench_rusage.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

using namespace hamilton;
namespace fs = std::filesystem;

namespace {

struct Options {
    std::string frames = "1-120";
    int povrayFrames = 10;
    int threads = 2;
    std::vector<std::string> overrides;
};

[[noreturn]] void usage(const char* message)
{
    std::fprintf(stderr,
                 "bench_batch: %s\nusage: bench_batch [--frames 1-120] [--povray-frames 10] [--threads 2] "
                 "[--set key=value]...\n",
                 message);
    std::exit(2);
}

Options parseArguments(int argc, char** argv)
{
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--help" || a == "-h") usage("renders scenes/slice-sweep.toml and compares with POV-Ray");
        if (i + 1 >= argc) usage(("missing value after " + a).c_str());
        const std::string v = argv[++i];
        if (a == "--frames") o.frames = v;
        else if (a == "--povray-frames") o.povrayFrames = std::atoi(v.c_str());
        else if (a == "--threads") o.threads = std::atoi(v.c_str());
        else if (a == "--set") o.overrides.push_back(v);
        else usage(("unknown option " + a).c_str());
    }
    return o;
}

/// Runs a command (argv) with its output discarded; its exit status.
int runQuietly(const std::vector<std::string>& args)
{
    const pid_t pid = fork();
    if (pid == 0) {
        const int null = open("/dev/null", O_WRONLY);
        dup2(null, 1);
        dup2(null, 2);
        std::vector<char*> argv;
        for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        execvp(argv[0], argv.data());
        _exit(127);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/// The POV-Ray version of the frame's parameters. POV-Ray's julia_fractal with
/// `slice <0,0,0,1>, w` samples x + y i + z j + w k, Hamilton's slice (docs/DESIGN.md §3.4);
/// `angle` is POV-Ray's horizontal field of view. `clock` carries w.
std::string povScene(const FrameParams& p, double precision)
{
    const double aspect = double(p.render.width) / p.render.height;
    const double halfVertical = p.camera.fov * 0.5 * 3.14159265358979323846 / 180.0;
    const double horizontalDegrees = 2.0 * std::atan(std::tan(halfVertical) * aspect) * 180.0 / 3.14159265358979323846;
    const LightParams& l = p.lights.at(0);
    const Quatd& c = p.fractal.c;
    char text[2048];
    std::snprintf(text, sizeof text,
                  "#version 3.7;\n"
                  "global_settings { assumed_gamma 1.0 }\n"
                  "background { rgb 0 }\n"
                  "camera { location <%.17g, %.17g, %.17g> look_at <%.17g, %.17g, %.17g> angle %.17g\n"
                  "         right x * image_width / image_height }\n"
                  "light_source { <%.17g, %.17g, %.17g> color rgb %.17g }\n"
                  "julia_fractal {\n"
                  "  <%.17g, %.17g, %.17g, %.17g> quaternion sqr\n"
                  "  max_iteration %d precision %g\n"
                  "  slice <0, 0, 0, 1>, clock\n"
                  "  pigment { rgb <%.17g, %.17g, %.17g> }\n"
                  "  finish { diffuse %.17g specular %.17g }\n"
                  "}\n",
                  p.camera.position.x, p.camera.position.y, p.camera.position.z, p.camera.lookAt.x, p.camera.lookAt.y,
                  p.camera.lookAt.z, horizontalDegrees, l.position.x, l.position.y, l.position.z, l.intensity, c.w,
                  c.x, c.y, c.z, p.fractal.maxIterations, precision, p.material.albedo.x, p.material.albedo.y,
                  p.material.albedo.z, p.material.diffuse, p.material.specular);
    return text;
}

} // namespace

int main(int argc, char** argv)
{
    const Options o = parseArguments(argc, argv);
    std::vector<std::string> overrides = {"render.width=1280", "render.height=720", "render.samples=1",
                                          "volume.voxel_size=0.005859375"};
    overrides.insert(overrides.end(), o.overrides.begin(), o.overrides.end());
    const fs::path out = fs::temp_directory_path() / ("hamilton-bench-batch-" + std::to_string(getpid()));
    overrides.push_back("output.image=\"" + (out / "hamilton/julia.####.exr").string() + "\"");

    try {
        const Scene scene = loadScene(HAMILTON_SOURCE_DIR "/scenes/slice-sweep.toml", overrides);
        const std::vector<int> frames = parseFrameList(o.frames);
        const FrameParams first = evaluateFrame(scene, frames.front());
        const double voxels = (first.volume.boundsMax.x - first.volume.boundsMin.x) / first.volume.voxelSize;
        std::printf("bench_batch: scenes/slice-sweep.toml, %dx%d, %d spp, %.0f^3 volume, frames %s (%zu), "
                    "%d threads\n",
                    first.render.width, first.render.height, first.render.samples, voxels, o.frames.c_str(),
                    frames.size(), o.threads);
        std::fflush(stdout);

        double load = 0;
        getloadavg(&load, 1);
        // --- Hamilton -------------------------------------------------------------
        batch::BatchSummary s;
        {
            const ThreadLimit limit(o.threads);
            batch::BatchOptions options;
            options.frames = frames;
            options.interactive = false;
            options.progress = false;
            s = batch::renderBatch(scene, options);
        }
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
        if (povFrames > 0 && runQuietly({"povray", "--version"}) == 127) {
            std::printf("povray: not installed; comparison skipped\n");
            povOk = false;
        }
        // Our time over the same first frames (the first includes the process's warm-up,
        // as POV-Ray's invocation includes its start-up).
        for (int i = 0; i < povFrames; ++i) hamiltonTotal += hamiltonSeconds[frames[size_t(i)]];
        if (povOk) {
            // POV-Ray's clock runs linearly from +KI at +KFI to +KF at +KFF: check that
            // the scene's slice does too on these frames, so both render the same sweep.
            const int f0 = frames[0], f1 = frames[size_t(povFrames - 1)];
            const double w0 = evaluateFrame(scene, f0).fractal.slice, w1 = evaluateFrame(scene, f1).fractal.slice;
            for (int i = 0; i < povFrames && povOk; ++i) {
                const int f = frames[size_t(i)];
                const double clock = f1 == f0 ? w0 : w0 + (w1 - w0) * double(f - f0) / double(f1 - f0);
                if (f != f0 + i || std::fabs(evaluateFrame(scene, f).fractal.slice - clock) > 1e-9) {
                    std::printf("povray: frames %d-%d are not consecutive with a linear slice; comparison skipped\n",
                                f0, f1);
                    povOk = false;
                }
            }
        }
        double povPerFrame = 0;
        if (povOk) {
            fs::create_directories(out / "povray");
            std::printf("POV-Ray 3.7, frames %d-%d in one animated invocation (+WT%d, no AA):\n", frames[0],
                        frames[size_t(povFrames - 1)], o.threads);
            for (const double precision : {200.0, 15.0}) {
                const std::string pov = (out / "povray/julia.pov").string();
                std::ofstream(pov) << povScene(first, precision);
                char range[128], clock[128], output[512];
                std::snprintf(range, sizeof range, "+KFI%d", frames[0]);
                std::snprintf(clock, sizeof clock, "+KI%.17g", evaluateFrame(scene, frames[0]).fractal.slice);
                std::snprintf(output, sizeof output, "+O%s/povray/julia.png", out.c_str());
                const std::string last = "+KFF" + std::to_string(frames[size_t(povFrames - 1)]);
                char clockEnd[128];
                std::snprintf(clockEnd, sizeof clockEnd, "+KF%.17g",
                              evaluateFrame(scene, frames[size_t(povFrames - 1)]).fractal.slice);
                const double cpu0 = bench::cpuSeconds(RUSAGE_CHILDREN);
                const auto start = std::chrono::steady_clock::now();
                const int rc = runQuietly({"povray", "+I" + pov, output, "+W" + std::to_string(first.render.width),
                                           "+H" + std::to_string(first.render.height), "-A",
                                           "+WT" + std::to_string(o.threads), "-D", "+FN", range, last, clock,
                                           clockEnd, "-GA"});
                const double seconds =
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
                if (rc != 0) {
                    std::printf("povray failed (exit %d)\n", rc);
                    povOk = false;
                    break;
                }
                const double cpu = (bench::cpuSeconds(RUSAGE_CHILDREN) - cpu0) / povFrames;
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
        std::printf("target < 0.4 s/frame: %s (%.3f); target >= 5x POV-Ray: %s%s\n", perFrame < 0.4 ? "met" : "missed",
                    perFrame, povOk ? (povTotal / hamiltonTotal >= 5 ? "met" : "missed") : "not measured", ratio);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_batch: %s\n", e.what());
        fs::remove_all(out);
        return 1;
    }
    fs::remove_all(out);
    return 0;
}
