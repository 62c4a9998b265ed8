// bench_volume_command: `hamilton volume` 512³ with its VDB file, as a user times it
// (issue 17), against a single-threaded dense scalar pass over the same grid.
//
//   build/bench/bench_volume_command [--n 512] [--repeat 3] [--dense-repeat 1]
//
// The scene is the benchmark's own copy of the classic scene (tools/bench/scenes/
// classic.toml: c = (−0.291, −0.399, 0.339, 0.437), w = 0, z², N = 10, bailout 4,
// ε = 0.003, [−1.5, 1.5]³, band 3) at h = 3/n. Printed, all in one run:
// - the whole command `HAMILTON_EXECUTABLE volume SCENE --set volume.voxel_size=3/n
//   --output FILE.vdb`: wall time of the process (fork to exit), best of --repeat,
//   and the stages of that best run: start-up (`hamilton volume --help`, the same
//   path with no work, best of --repeat), build and write (the command's own line:
//   "build B s, write W s"), and the rest (exit, freeing the grids);
// - the same build and writeVdb in this process, best of --repeat (warm memory);
// - the peer: the scalar reference kernel (fractal::sample, double) at every voxel
//   centre of the n³ index box, one thread, no culling, no grid: what a plain dense
//   program does before it writes anything; and the ratio peer / command (issue 17's
//   target: ≥ 8× at 512³).
// The machine's load average is printed with the figures: on a shared machine compare
// only figures from the same run.

#include "fractal/julia.h"
#include "fractal/volume.h"
#include "util/parallel.h"
#include "util/process.h"
#include "util/progress.h"

#include "bench_process.h"
#include "bench_rusage.h"

#include <openvdb/io/File.h>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

using namespace hamilton;
using Clock = std::chrono::steady_clock;

namespace {

FractalParams classic()
{
    FractalParams f;
    f.c = Quatd(-0.291, -0.399, 0.339, 0.437);
    f.slice = 0;
    f.maxIterations = 10;
    f.bailout = 4;
    f.epsilon = 0.003;
    return f;
}

/// One run of a command (bench_process.h); exits the benchmark when it fails.
bench::ProcessRun run(const std::vector<std::string>& args)
{
    bench::ProcessRun r = bench::runTimed(args);
    if (r.status != 0) {
        std::fprintf(stderr, "bench_volume_command: %s failed (%d): %s\n", args[1].c_str(), r.status, r.err.c_str());
        std::exit(1);
    }
    return r;
}

/// The scalar reference kernel at every voxel centre of `box`, one thread; returns
/// the seconds, and the sum of the distances in `checksum` (keeps the work alive).
double densePass(const FractalParams& f, const openvdb::CoordBBox& box, double h, double& checksum)
{
    double sum = 0;
    const Clock::time_point t = Clock::now();
    for (int i = box.min().x(); i <= box.max().x(); ++i)
        for (int j = box.min().y(); j <= box.max().y(); ++j)
            for (int k = box.min().z(); k <= box.max().z(); ++k) {
                const fractal::JuliaSample s = fractal::sample(f, Vec3d(i * h, j * h, k * h));
                sum += s.distance;
            }
    const double seconds = secondsSince(t);
    benchmark::DoNotOptimize(sum);
    checksum = sum;
    return seconds;
}

} // namespace

int main(int argc, char** argv)
{
    int n = 512, repeat = 3, denseRepeat = 1;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--n") && i + 1 < argc) n = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = std::max(1, std::atoi(argv[++i]));
        else if (!std::strcmp(argv[i], "--dense-repeat") && i + 1 < argc)
            denseRepeat = std::max(1, std::atoi(argv[++i]));
        else {
            std::fprintf(stderr, "usage: bench_volume_command [--n 512] [--repeat 3] [--dense-repeat 1]\n");
            return 2;
        }
    }
    const std::string dir =
        (std::filesystem::temp_directory_path() / ("hamilton-bench-volume-" + std::to_string(getpid()))).string();
    std::filesystem::create_directories(dir);
    const double h = 3.0 / n;
    const std::string scene = std::string(HAMILTON_SOURCE_DIR) + "/tools/bench/scenes/classic.toml";
    const std::string vdb = dir + "/classic.vdb";
    char voxelSize[64];
    std::snprintf(voxelSize, sizeof voxelSize, "volume.voxel_size=%.17g", h);

    std::printf("bench_volume_command: %d^3 classic set (tools/bench/scenes/classic.toml), %d threads, best of %d, "
                "load average %s\n",
                n, threadCount(), repeat, bench::loadAverage().c_str());
    std::fflush(stdout);

    // The whole command and its start-up, interleaved so that both see the same load.
    bench::ProcessRun command;
    command.wall = 1e30;
    double startup = 1e30, commandCpu = 1e30;
    for (int rep = 0; rep < repeat; ++rep) {
        startup = std::min(startup, run({HAMILTON_EXECUTABLE, "volume", "--help"}).wall);
        const bench::ProcessRun r = run({HAMILTON_EXECUTABLE, "volume", scene, "--set", voxelSize, "--output", vdb});
        commandCpu = std::min(commandCpu, r.cpu);
        if (r.wall < command.wall) command = r;
    }
    const double fileMiB = double(std::filesystem::file_size(vdb)) / (1 << 20);
    double commandBuild = 0, commandWrite = 0;
    const size_t at = command.err.find("build ");
    if (at == std::string::npos ||
        std::sscanf(command.err.c_str() + at, "build %lf s, write %lf s", &commandBuild, &commandWrite) != 2)
        std::fprintf(stderr, "bench_volume_command: no \"build B s, write W s\" in: %s", command.err.c_str());

    // The same stages in this process, best of --repeat (memory already mapped).
    FractalParams f = classic();
    VolumeParams v;
    v.voxelSize = h;
    fractal::VdbMetadata meta;
    meta.fractal = f;
    meta.volume = v;
    double buildBest = 1e30, writeBest = 1e30, buildCpu = 1e30, writeCpu = 1e30, fileBest = 1e30, fileCpu = 1e30;
    size_t active = 0;
    for (int rep = 0; rep < repeat; ++rep) {
        double c0 = bench::cpuSeconds();
        Clock::time_point t = Clock::now();
        const fractal::Volume vol = fractal::buildVolume(f, v);
        buildBest = std::min(buildBest, secondsSince(t));
        buildCpu = std::min(buildCpu, bench::cpuSeconds() - c0);
        c0 = bench::cpuSeconds();
        t = Clock::now();
        fractal::writeVdb(dir + "/inprocess.vdb", vol, meta);
        writeBest = std::min(writeBest, secondsSince(t));
        writeCpu = std::min(writeCpu, bench::cpuSeconds() - c0);
        // The baseline: OpenVDB's own io::File::write of the same grids (one thread,
        // std::ofstream), as writeVdb did before issue 17.
        c0 = bench::cpuSeconds();
        t = Clock::now();
        {
            openvdb::io::File file(dir + "/openvdb.vdb");
            file.setCompression(openvdb::io::COMPRESS_ACTIVE_MASK | openvdb::io::COMPRESS_BLOSC);
            file.write(openvdb::GridCPtrVec{vol.surface, vol.density, vol.iterations});
            file.close();
        }
        fileBest = std::min(fileBest, secondsSince(t));
        fileCpu = std::min(fileCpu, bench::cpuSeconds() - c0);
        active = vol.stats.activeVoxels;
    }

    // The peer: one thread, the scalar kernel at every voxel centre.
    const openvdb::CoordBBox box = fractal::indexBoundsFor(v);
    double dense = 1e30, checksum = 0;
    for (int rep = 0; rep < denseRepeat; ++rep) dense = std::min(dense, densePass(f, box, h, checksum));
    const double points = double(box.volume());

    std::printf("  hamilton volume (whole process)   %7.3f s   (cpu %.3f s, best; %zu active voxels, file %.1f MiB)\n",
                command.wall, commandCpu, active, fileMiB);
    std::printf("    start-up (volume --help)        %7.3f s\n", startup);
    std::printf("    build (the command's line)      %7.3f s\n", commandBuild);
    std::printf("    write (the command's line)      %7.3f s\n", commandWrite);
    std::printf("    rest (exit, freeing, parsing)   %7.3f s\n", command.wall - startup - commandBuild - commandWrite);
    std::printf("  in this process, best of %d: build %.3f s (cpu %.3f s)\n", repeat, buildBest, buildCpu);
    std::printf("    writeVdb                     %.3f s (cpu %.3f s)\n", writeBest, writeCpu);
    std::printf("    openvdb::io::File::write     %.3f s (cpu %.3f s): writeVdb is %.2fx faster (cpu %.2fx less)\n",
                fileBest, fileCpu, fileBest / writeBest, fileCpu / writeCpu);
    std::printf("  dense scalar pass, one thread     %7.3f s   (%.0f points, %.1f Mpoints/s, checksum %.6g)\n", dense,
                points, points / dense * 1e-6, checksum);
    std::printf("  dense scalar / hamilton volume    %7.2fx   (issue 17 target: >= 8x)\n", dense / command.wall);
    std::printf("  load average after the run: %s\n", bench::loadAverage().c_str());
    std::filesystem::remove_all(dir);
    return 0;
}
