// bench_commands: whole `hamilton` processes as a user times them (issue 17), each
// against its peer measured in the same run, interleaved run by run so that both see
// the same load on a shared machine:
//
//   build/bench/bench_commands [--threads 2] [--repeat 10] [--render-repeat 3]
//                              [--frames 51-60] [--long-frames 1-120] [--keep DIR]
//
// - start-up: `hamilton --help` and `hamilton check tools/bench/scenes/classic.toml`
//   against `/bin/true` (the floor of fork, exec and exit); median and best of
//   --repeat runs; target: median ≤ 0.06 s.
// - the classic still (tools/bench/scenes/classic.toml: 512³ volume, 1 spp, hard
//   shadows, every layer) at 1920×1080 and 640×480, `hamilton render SCENE --output
//   DIR/classic.####.exr --threads N`, against `povray` precision 200 of the same
//   frame (bench_povray.h) at the same size and threads; best of --render-repeat;
//   ratio POV-Ray / ours; targets ≥ 7× (1920×1080) and ≥ 4× (640×480).
// - the slice sweep (tools/bench/scenes/slice-sweep.toml: 1280×720, a 512³ volume
//   rebuilt every frame, 1 spp, hard shadows, refine off) over --frames (one command)
//   and --long-frames (a longer run; "none" skips it), every layer and RGBA + Z only
//   (`--set 'output.layers=["rgba","z"]'`; the row says "output.layers not available"
//   where `hamilton check` refuses the key), against POV-Ray animated by its clock
//   (one invocation over the same frames, the slice from +KI to +KF; the scene's
//   linear track matches it exactly, which is checked), precision 200; best of
//   --render-repeat for the short window, one run for the long one; per frame is the
//   command's wall time over its frames; targets ≥ 3.5× (every layer) and ≥ 5×
//   (RGBA + Z).
// Under each of our rows: the command's own summary line (build, render, write) and
// the rest of its wall time (start-up, volume memory, exit). The load average is
// printed with every group. POV-Ray absent: its rows say so and ratios are skipped.

#include "core/scene.h"
#include "util/frames.h"

#include "bench_povray.h"
#include "bench_process.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

using namespace hamilton;
namespace fs = std::filesystem;

namespace {

const std::string kClassic = HAMILTON_SOURCE_DIR "/tools/bench/scenes/classic.toml";
const std::string kSweep = HAMILTON_SOURCE_DIR "/tools/bench/scenes/slice-sweep.toml";
const std::string kLayersRgbaZ = "output.layers=[\"rgba\",\"z\"]";

struct Options {
    int threads = 2;
    int repeat = 10;
    int renderRepeat = 3;
    std::string frames = "51-60";
    std::string longFrames = "1-120";
    std::string keep;
};

[[noreturn]] void usage(const std::string& message)
{
    std::fprintf(stderr,
                 "bench_commands: %s\nusage: bench_commands [--threads 2] [--repeat 10] [--render-repeat 3] "
                 "[--frames 51-60] [--long-frames 1-120|none] [--keep DIR]\n",
                 message.c_str());
    std::exit(2);
}

Options parseArguments(int argc, char** argv)
{
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--help" || a == "-h") usage("times whole hamilton processes against their peers");
        if (i + 1 >= argc) usage("missing value after " + a);
        const std::string v = argv[++i];
        if (a == "--threads") o.threads = std::max(1, std::atoi(v.c_str()));
        else if (a == "--repeat") o.repeat = std::max(1, std::atoi(v.c_str()));
        else if (a == "--render-repeat") o.renderRepeat = std::max(1, std::atoi(v.c_str()));
        else if (a == "--frames") o.frames = v;
        else if (a == "--long-frames") o.longFrames = v;
        else if (a == "--keep") o.keep = v;
        else usage("unknown option " + a);
    }
    return o;
}

/// A run that must succeed: exits the benchmark with the command's stderr otherwise.
bench::ProcessRun mustRun(const std::vector<std::string>& args)
{
    bench::ProcessRun r = bench::runTimed(args);
    if (r.status != 0) {
        std::string line;
        for (const std::string& a : args) line += a + " ";
        std::fprintf(stderr, "bench_commands: failed (exit %d): %s\n%s", r.status, line.c_str(), r.err.c_str());
        std::exit(1);
    }
    return r;
}

/// The batch summary line a render prints ("hamilton: N frames (…) in T s: build B s
/// (V volumes), render R s, write W s; …") and the rest of the wall time beside it.
void printSummary(const bench::ProcessRun& r)
{
    for (std::size_t pos = r.err.find("hamilton: "); pos != std::string::npos; pos = r.err.find("hamilton: ", pos + 1)) {
        const std::size_t end = r.err.find('\n', pos);
        const std::string line = r.err.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
        int frames = 0, rendered = 0, skipped = 0, volumes = 0;
        double total = 0, build = 0, render = 0, write = 0;
        if (std::sscanf(line.c_str(),
                        "hamilton: %d frames (%d rendered, %d skipped) in %lf s: build %lf s (%d volumes), render "
                        "%lf s, write %lf s",
                        &frames, &rendered, &skipped, &total, &build, &volumes, &render, &write) == 8) {
            // The summary's figures are rounded to 0.01 s. An overlapped write (the
            // batch writes frame N while N+1 builds) makes the stages add up to more
            // than the batch: the excess ran beside the build.
            const double rest = total - build - render - write;
            char split[96];
            if (rest < -0.02) std::snprintf(split, sizeof split, "; %.2f s of the write ran beside builds", -rest);
            else std::snprintf(split, sizeof split, " + other %.2f", std::max(rest, 0.0));
            std::printf("      its summary: batch %.2f s = build %.2f + render %.2f + write %.2f%s; process %.3f s, "
                        "of which outside the batch (start-up, loading, exit) %.3f s\n",
                        total, build, render, write, split, r.wall, r.wall - total);
            return;
        }
    }
    std::printf("      (no summary line)\n");
}

struct Row {
    bench::Timings timings;
    bench::ProcessRun best; ///< the fastest run, for its summary line
    bool measured = false;
    void add(const bench::ProcessRun& r)
    {
        if (!measured || r.wall < best.wall) best = r;
        timings.add(r);
        measured = true;
    }
};

/// The wall-clock ratio against its target, and the CPU-time ratio beside it (which a
/// loaded machine moves less: each side's CPU seconds, whatever share it got).
void printTarget(const char* what, const Row& peer, const Row& ours, double target)
{
    const double ratio = peer.timings.bestWall() / ours.timings.bestWall();
    std::printf("    %s: %.2fx wall (target >= %gx: %s); %.2fx CPU\n", what, ratio, target,
                ratio >= target ? "met" : "missed", peer.timings.bestCpu() / ours.timings.bestCpu());
}

// --- Start-up ----------------------------------------------------------------------

void startup(const Options& o)
{
    std::printf("\nstart-up, %d runs each, interleaved; load average %s\n", o.repeat, bench::loadAverage().c_str());
    Row floor, help, check;
    for (int i = 0; i < o.repeat; ++i) {
        floor.add(mustRun({"/bin/true"}));
        help.add(mustRun({HAMILTON_EXECUTABLE, "--help"}));
        check.add(mustRun({HAMILTON_EXECUTABLE, "check", kClassic}));
    }
    const double base = floor.timings.medianWall();
    const auto print = [&](const char* what, const Row& r, bool target) {
        const double median = r.timings.medianWall();
        std::printf("  %-44s median %.4f s, best %.4f s (%.1fx /bin/true)%s\n", what, median, r.timings.bestWall(),
                    median / base,
                    target ? (median <= 0.06 ? "; target <= 0.06 s: met" : "; target <= 0.06 s: missed") : "");
    };
    print("/bin/true (fork, exec, exit)", floor, false);
    print("hamilton --help", help, true);
    print("hamilton check tools/bench/scenes/classic.toml", check, true);
}

// --- The classic still ---------------------------------------------------------------

void classic(const Options& o, const fs::path& dir, bool povray, int width, int height, double target)
{
    const std::string size = std::to_string(width) + "x" + std::to_string(height);
    std::vector<std::string> overrides = {"render.width=" + std::to_string(width),
                                          "render.height=" + std::to_string(height)};
    const FrameParams p = evaluateFrame(loadScene(kClassic, overrides), 1);
    const std::string pov = (dir / ("classic_" + size + ".pov")).string();
    std::ofstream(pov) << bench::povrayScene(p, 200);
    std::vector<std::string> ours = {HAMILTON_EXECUTABLE, "render", kClassic, "--output",
                                     (dir / ("classic_" + size + ".####.exr")).string(),
                                     "--threads", std::to_string(o.threads)};
    for (const std::string& s : overrides) ours.insert(ours.end(), {"--set", s});
    const std::vector<std::string> theirs =
        bench::povrayCommand(pov, (dir / ("classic_" + size + ".png")).string(), width, height, o.threads);

    std::printf("\nclassic still %s, 512^3, every layer, best of %d; load average %s\n", size.c_str(),
                o.renderRepeat, bench::loadAverage().c_str());
    Row h, r;
    for (int i = 0; i < o.renderRepeat; ++i) {
        h.add(mustRun(ours));
        if (povray) r.add(mustRun(theirs));
    }
    std::printf("  hamilton render               %7.3f s (median %.3f s, %.3f CPU s)\n", h.timings.bestWall(),
                h.timings.medianWall(), h.timings.bestCpu());
    printSummary(h.best);
    if (!povray) {
        std::printf("  povray: not installed; comparison skipped\n");
        return;
    }
    std::printf("  povray precision 200          %7.3f s (median %.3f s, %.3f CPU s)\n", r.timings.bestWall(),
                r.timings.medianWall(), r.timings.bestCpu());
    printTarget(("POV-Ray / hamilton, " + size).c_str(), r, h, target);
}

// --- The slice sweep -----------------------------------------------------------------

void sweep(const Options& o, const fs::path& dir, bool povray, bool layers, const std::string& list, int repeat)
{
    const Scene scene = loadScene(kSweep);
    const std::vector<int> frames = parseFrameList(list);
    const FrameParams p = evaluateFrame(scene, frames.front());
    const double n = double(frames.size());
    std::printf("\nslice sweep %dx%d, 512^3 rebuilt per frame, frames %s (%zu) in one command, best of %d; "
                "load average %s\n",
                p.render.width, p.render.height, list.c_str(), frames.size(), repeat, bench::loadAverage().c_str());
    const auto ours = [&](bool rgbaZ) {
        std::vector<std::string> args = {HAMILTON_EXECUTABLE, "render", kSweep, "--frames", list, "--output",
                                         (dir / (rgbaZ ? "sweep_rgbaz.####.exr" : "sweep.####.exr")).string(),
                                         "--threads", std::to_string(o.threads)};
        if (rgbaZ) args.insert(args.end(), {"--set", kLayersRgbaZ});
        return args;
    };
    bench::PovrayAnimation clock;
    const bool comparable = povray && bench::povrayClock(scene, frames, clock);
    if (povray && !comparable)
        std::printf("  povray: frames %s are not consecutive with a linear slice; comparison skipped\n", list.c_str());
    const std::string pov = (dir / "sweep.pov").string();
    std::ofstream(pov) << bench::povrayScene(p, 200, true);
    const std::vector<std::string> theirs = bench::povrayCommand(pov, (dir / "sweep.png").string(), p.render.width,
                                                                 p.render.height, o.threads, &clock);
    Row all, rgbaZ, r;
    for (int i = 0; i < repeat; ++i) {
        all.add(mustRun(ours(false)));
        if (layers) rgbaZ.add(mustRun(ours(true)));
        if (comparable) r.add(mustRun(theirs));
    }
    const auto print = [&](const char* what, const Row& row) {
        std::printf("  %-36s %7.2f s = %.3f s/frame (%.2f frames/s; %.3f CPU s/frame)\n", what,
                    row.timings.bestWall(), row.timings.bestWall() / n, n / row.timings.bestWall(),
                    row.timings.bestCpu() / n);
    };
    print("hamilton render, every layer", all);
    printSummary(all.best);
    if (layers) {
        print("hamilton render, RGBA + Z", rgbaZ);
        printSummary(rgbaZ.best);
    } else {
        std::printf("  hamilton render, RGBA + Z: output.layers not available\n");
    }
    if (!comparable) return;
    print("povray animated, precision 200", r);
    printTarget("POV-Ray / hamilton, every layer", r, all, 3.5);
    if (layers) printTarget("POV-Ray / hamilton, RGBA + Z", r, rgbaZ, 5);
}

} // namespace

int main(int argc, char** argv)
{
    const Options o = parseArguments(argc, argv);
    std::setvbuf(stdout, nullptr, _IOLBF, 0); // rows appear as they are measured
    const fs::path dir = o.keep.empty() ? fs::temp_directory_path() / ("hamilton-bench-commands-" +
                                                                        std::to_string(getpid()))
                                        : fs::path(o.keep);
    fs::create_directories(dir);
    std::printf("bench_commands: %s, %d threads, %ld cores; load average %s\n", HAMILTON_EXECUTABLE, o.threads,
                sysconf(_SC_NPROCESSORS_ONLN), bench::loadAverage().c_str());
    try {
        const bool povray = bench::isInstalled("povray");
        if (!povray) std::printf("povray: not installed; its comparisons are skipped\n");
        const bool layers = bench::runTimed({HAMILTON_EXECUTABLE, "check", kSweep, "--set", kLayersRgbaZ}).status == 0;

        startup(o);
        classic(o, dir, povray, 1920, 1080, 7);
        classic(o, dir, povray, 640, 480, 4);
        sweep(o, dir, povray, layers, o.frames, o.renderRepeat);
        if (o.longFrames != "none") sweep(o, dir, povray, layers, o.longFrames, 1);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_commands: %s\n", e.what());
        if (o.keep.empty()) fs::remove_all(dir);
        return 1;
    }
    std::printf("\nload average at the end: %s\n", bench::loadAverage().c_str());
    if (o.keep.empty()) fs::remove_all(dir);
    return 0;
}
