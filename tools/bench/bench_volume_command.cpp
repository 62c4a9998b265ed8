// bench_volume_command: `hamilton volume` with its VDB file, as a user times it (issues
// 17 and 29), at several resolutions, against a baseline `hamilton` and against a
// single-threaded dense scalar pass over the same lattice, all in one run.
//
//   build/bench/bench_volume_command [--sizes 256,512,1024] [--repeat 3]
//                                    [--baseline OTHER/hamilton] [--dense-n 512]
//
// The scene is the benchmark's own copy of the classic scene (tools/bench/scenes/
// classic.toml: the fractal and volume of scenes/classic.toml, c = (−0.291, −0.399,
// 0.339, 0.437), w = 0, z², N = 10, bailout 4, ε = 0.003, [−1.5, 1.5]³, band 3) at
// h = 3/n. For each n of --sizes the whole command `hamilton volume SCENE --set
// volume.voxel_size=3/n --output FILE.vdb` runs --repeat times, and with --baseline
// (another build's `hamilton`, e.g. main's) the baseline runs as often, in turn with
// it (A B A B …) so that both see the same load. Printed, as the medians of the runs
// (a Markdown table, issue 29's columns): the active voxels, build and write (the
// command's own line: "build B s, write W s"), the file's size, the peak resident set
// (GNU time's %M: the process runs under /usr/bin/time), the whole process's wall
// time, and each figure's ratio this / baseline.
//
// Then the peer at n = --dense-n: a plain dense program's work before it writes
// anything, the scalar kernel in float (the builder's precision) with the scene's
// iteration count and bailout, its distance estimate and smooth count at every voxel
// centre of the n³ index box, one thread, no culling, no grid; and the ratio peer /
// whole command (target ≥ 8× at 512³). At the largest size, write / build (issue
// 29's target: ≤ 0.5 at 1024³). The load average is printed with the figures: on a
// shared machine compare only figures from the same run.

#include "fractal/formula.h"
#include "fractal/julia.h"
#include "fractal/volume.h"
#include "util/process.h"
#include "util/progress.h"

#include "bench_process.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

using namespace hamilton;
using Clock = std::chrono::steady_clock;

namespace {

/// The medians' inputs of one command at one size.
struct Runs {
    std::vector<double> wall, build, write, fileMiB, rssMiB, active;
    static double median(std::vector<double> v) { return bench::Timings::median(std::move(v)); }
};

/// One run of `hamilton volume` at voxel size `voxelSize` under /usr/bin/time, its
/// figures added to `runs`; exits the benchmark when it fails.
void runVolume(const std::string& hamilton, const std::string& scene, const std::string& voxelSize,
               const std::string& vdb, Runs& runs)
{
    const bench::ProcessRun r = bench::runTimed({"/usr/bin/time", "-f", "bench-peak-rss-kib %M", hamilton, "volume",
                                                 scene, "--set", voxelSize, "--output", vdb});
    double build = 0, write = 0, rssKiB = 0;
    size_t active = 0;
    const size_t line = r.err.find("hamilton: volume: frame");
    const size_t rss = r.err.rfind("bench-peak-rss-kib ");
    if (r.status != 0 || line == std::string::npos || rss == std::string::npos ||
        std::sscanf(r.err.c_str() + line, "hamilton: volume: frame %*d: %zu active voxels, build %lf s, write %lf s",
                    &active, &build, &write) != 3 ||
        std::sscanf(r.err.c_str() + rss, "bench-peak-rss-kib %lf", &rssKiB) != 1) {
        std::fprintf(stderr, "bench_volume_command: %s volume failed (%d): %s\n", hamilton.c_str(), r.status,
                     r.err.c_str());
        std::exit(1);
    }
    runs.wall.push_back(r.wall);
    runs.build.push_back(build);
    runs.write.push_back(write);
    runs.active.push_back(double(active));
    runs.fileMiB.push_back(double(std::filesystem::file_size(vdb)) / (1 << 20));
    runs.rssMiB.push_back(rssKiB / 1024.0);
}

/// The scalar Julia iteration of fractal::iterate (julia.h) in float: z ← z² + c with
/// z' ← 2 z z' until |z|² > R² or N steps, then the distance estimate and the smooth
/// count (escaped) or the interior distance (not escaped), as the builder stores them.
/// Returns distance + smooth count (the sum keeps both alive).
float floatSample(const Quatf& c, float w, float bailout, int maxIterations, float x, float y, float z)
{
    Quatf q(w, x, y, z), dq(1, 0, 0, 0);
    const float bailout2 = bailout * bailout;
    int n = 0;
    bool escaped = false;
    for (; n < maxIterations; ++n) {
        fractal::SquareFormula{}.step(q, dq, c); // formula.h's z² + c, in float
        if (normSquared(q) > bailout2) {
            escaped = true;
            ++n;
            break;
        }
    }
    const float zNorm = std::sqrt(normSquared(q)), dzNorm = std::sqrt(normSquared(dq));
    if (escaped) {
        const float smooth = float(n) + 1.0f - std::log(std::log(zNorm) / std::log(bailout)) / std::log(2.0f);
        return std::min(1.0f, 0.5f * zNorm * std::log(zNorm) / dzNorm) + smooth;
    }
    const float inside = zNorm * (std::log(zNorm) - std::log(bailout)) / dzNorm; // NaN, -inf: deep inside
    return (inside < 0.0f ? std::max(-1.0f, inside) : 0.0f) + float(maxIterations + 1);
}

/// The float scalar kernel at every voxel centre of `box` (h: voxel size), one thread;
/// returns the seconds and the sum of the results in `checksum`.
double densePass(const FractalParams& f, const openvdb::CoordBBox& box, double h, double& checksum)
{
    const Quatf c(float(f.c.w), float(f.c.x), float(f.c.y), float(f.c.z));
    const float w = float(f.slice), bailout = float(f.bailout), hf = float(h);
    double sum = 0;
    const Clock::time_point t = Clock::now();
    for (int i = box.min().x(); i <= box.max().x(); ++i)
        for (int j = box.min().y(); j <= box.max().y(); ++j) {
            float row = 0;
            for (int k = box.min().z(); k <= box.max().z(); ++k)
                row += floatSample(c, w, bailout, f.maxIterations, float(i) * hf, float(j) * hf, float(k) * hf);
            sum += row;
        }
    const double seconds = secondsSince(t);
    benchmark::DoNotOptimize(sum);
    checksum = sum;
    return seconds;
}

std::vector<int> parseSizes(const char* text)
{
    std::vector<int> sizes;
    std::stringstream in(text);
    for (std::string item; std::getline(in, item, ',');)
        if (const int n = std::atoi(item.c_str()); n > 0) sizes.push_back(n);
    return sizes;
}

std::string ratio(double a, double b)
{
    char s[32];
    std::snprintf(s, sizeof s, "%.2f×", b > 0 ? a / b : 0.0);
    return s;
}

} // namespace

int main(int argc, char** argv)
{
    int repeat = 3, denseN = 512;
    std::vector<int> sizes = {256, 512, 1024};
    std::string baseline;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--sizes") && i + 1 < argc) sizes = parseSizes(argv[++i]);
        else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = std::max(1, std::atoi(argv[++i]));
        else if (!std::strcmp(argv[i], "--baseline") && i + 1 < argc) baseline = argv[++i];
        else if (!std::strcmp(argv[i], "--dense-n") && i + 1 < argc) denseN = std::max(0, std::atoi(argv[++i]));
        else {
            std::fprintf(stderr, "usage: bench_volume_command [--sizes 256,512,1024] [--repeat 3] "
                                 "[--baseline OTHER/hamilton] [--dense-n 512 (0: none)]\n");
            return 2;
        }
    }
    if (sizes.empty()) sizes = {512};
    const std::string dir =
        (std::filesystem::temp_directory_path() / ("hamilton-bench-volume-" + std::to_string(getpid()))).string();
    std::filesystem::create_directories(dir);
    const std::string scene = std::string(HAMILTON_SOURCE_DIR) + "/tools/bench/scenes/classic.toml";
    const std::string vdb = dir + "/classic.vdb";

    std::printf("bench_volume_command: classic set (tools/bench/scenes/classic.toml), `hamilton volume` whole "
                "processes, median of %d%s, load average %s\n",
                repeat, baseline.empty() ? "" : (", in turn with the baseline " + baseline).c_str(),
                bench::loadAverage().c_str());
    std::printf("  this: %s\n\n", HAMILTON_EXECUTABLE);
    std::printf("| resolution | hamilton | active voxels | build | write | file | peak RSS | whole process |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
    std::fflush(stdout);

    double commandAtDense = 0, baselineAtDense = 0;
    double lastWrite = 0, lastBuild = 0, lastBaseWrite = 0, lastBaseBuild = 0;
    for (const int n : sizes) {
        char voxelSize[64];
        std::snprintf(voxelSize, sizeof voxelSize, "volume.voxel_size=%.17g", 3.0 / n);
        Runs mine, base;
        for (int rep = 0; rep < repeat; ++rep) {
            runVolume(HAMILTON_EXECUTABLE, scene, voxelSize, vdb, mine);
            if (!baseline.empty()) runVolume(baseline, scene, voxelSize, vdb, base);
        }
        const auto row = [&](const char* who, const Runs& r) {
            std::printf("| %d³ | %s | %.1f M | %.2f s | %.2f s | %.1f MiB | %.0f MiB | %.2f s |\n", n, who,
                        Runs::median(r.active) * 1e-6, Runs::median(r.build), Runs::median(r.write),
                        Runs::median(r.fileMiB), Runs::median(r.rssMiB), Runs::median(r.wall));
        };
        row("this", mine);
        if (!baseline.empty()) {
            row("baseline", base);
            const auto m = [](const Runs& r, std::vector<double> Runs::*v) { return Runs::median(r.*v); };
            std::printf("| %d³ | this / baseline | %s | %s | %s | %s | %s | %s |\n", n,
                        ratio(m(mine, &Runs::active), m(base, &Runs::active)).c_str(),
                        ratio(m(mine, &Runs::build), m(base, &Runs::build)).c_str(),
                        ratio(m(mine, &Runs::write), m(base, &Runs::write)).c_str(),
                        ratio(m(mine, &Runs::fileMiB), m(base, &Runs::fileMiB)).c_str(),
                        ratio(m(mine, &Runs::rssMiB), m(base, &Runs::rssMiB)).c_str(),
                        ratio(m(mine, &Runs::wall), m(base, &Runs::wall)).c_str());
            lastBaseWrite = m(base, &Runs::write);
            lastBaseBuild = m(base, &Runs::build);
            if (n == denseN) baselineAtDense = m(base, &Runs::wall);
        }
        std::fflush(stdout);
        lastWrite = Runs::median(mine.write);
        lastBuild = Runs::median(mine.build);
        if (n == denseN) commandAtDense = Runs::median(mine.wall);
    }
    std::printf("\n  write / build at %d³: this %.2f", sizes.back(), lastBuild > 0 ? lastWrite / lastBuild : 0.0);
    if (!baseline.empty()) std::printf(", baseline %.2f", lastBaseBuild > 0 ? lastBaseWrite / lastBaseBuild : 0.0);
    std::printf("   (issue 29 target at 1024³: <= 0.5)\n");

    if (denseN > 0) {
        FractalParams f;
        f.c = Quatd(-0.291, -0.399, 0.339, 0.437);
        f.slice = 0;
        f.maxIterations = 10;
        f.bailout = 4;
        VolumeParams v;
        v.voxelSize = 3.0 / denseN;
        const openvdb::CoordBBox box = fractal::indexBoundsFor(v);
        double checksum = 0;
        const double dense = densePass(f, box, v.voxelSize, checksum);
        const double points = double(box.volume());
        std::printf("  dense scalar pass (float), one thread, %d³   %.3f s   (%.0f points, %.1f Mpoints/s, checksum "
                    "%.6g)\n",
                    denseN, dense, points, points / dense * 1e-6, checksum);
        if (commandAtDense > 0)
            std::printf("  dense scalar / hamilton volume %d³: this %.2f×", denseN, dense / commandAtDense);
        if (baselineAtDense > 0) std::printf(", baseline %.2f×", dense / baselineAtDense);
        if (commandAtDense > 0) std::printf("   (target: >= 8× at 512³)\n");
    }
    std::printf("  load average after the run: %s\n", bench::loadAverage().c_str());
    std::filesystem::remove_all(dir);
    return 0;
}
