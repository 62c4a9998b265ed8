// bench_mesh: `hamilton mesh` at 256³, 512³, 1024³ and adaptivity 0 / 0.1 / 0.3 (issue 16).
//
//   build/bench/bench_mesh [--max 1024] [--memory-limit GiB] [--no-command] [--dir DIR]
//
// For the classic scene (scenes/classic.toml: c = (−0.291, −0.399, 0.339, 0.437), w = 0,
// N = 10, ε = 0.003) over [−1.5, 1.5]³ with volume.voxel_size = 3/n, n = 256 .. --max:
// - in process: the volume build (fractal::buildVolume, the `iterations` grid included,
//   as PLY output needs), then per adaptivity the meshing stage (tools::volumeToMesh)
//   and the attributes (orientation, compaction, normals, iterations), the PLY and STL
//   writes, their sizes, points and faces, and whether the mesh is watertight;
// - the whole command, `hamilton mesh scenes/classic.toml --set volume.voxel_size=3/n
//   --adaptivity A --normals --output DIR/m.ply`, wall-clock seconds of the child.
// The baseline, measured in the same run, is the volume build the mesh is made from:
// "mesh / build" is the meshing stage's time over the build's (what meshing adds to a
// frame we already build to render).

#include "fractal/volume.h"
#include "mesh/mesh.h"
#include "mesh/mesh_io.h"
#include "util/process.h"

#include "bench_rusage.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

using namespace hamilton;

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
double mib(const std::string& path) { return double(std::filesystem::file_size(path)) / double(1 << 20); }

} // namespace

int main(int argc, char** argv)
{
    int maxN = 1024;
    double memoryLimit = 0;
    bool command = true;
    std::string dir = std::filesystem::temp_directory_path() / ("bench_mesh-" + std::to_string(::getpid()));
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--max" && i + 1 < argc) maxN = std::atoi(argv[++i]);
        else if (a == "--memory-limit" && i + 1 < argc) memoryLimit = std::atof(argv[++i]);
        else if (a == "--no-command") command = false;
        else if (a == "--dir" && i + 1 < argc) dir = argv[++i];
        else {
            std::fprintf(stderr, "usage: bench_mesh [--max 1024] [--memory-limit GiB] [--no-command] [--dir DIR]\n");
            return 2;
        }
    }
    std::filesystem::create_directories(dir);
    std::printf("bench_mesh: classic scene, [-1.5, 1.5]^3, %u hardware threads, files in %s\n",
                std::thread::hardware_concurrency(), dir.c_str());
    std::printf("%6s %5s %8s %8s %8s %8s %9s %9s %8s %8s %7s %8s %8s %9s %6s\n", "n", "adapt", "build_s", "mesh_s",
                "attr_s", "mesh/bld", "points", "faces", "ply_MiB", "stl_MiB", "ply_s", "stl_s", "cmd_s", "cmd/bld",
                "tight");
    FractalParams fractal;
    fractal.c = Quatd(-0.291, -0.399, 0.339, 0.437);
    fractal.epsilon = 0.003;
    for (int n = 256; n <= maxN; n *= 2) {
        VolumeParams volume;
        volume.voxelSize = 3.0 / n;
        volume.memoryLimitGiB = memoryLimit;
        fractal::BuildOptions build;
        build.buildDensity = false;
        Clock::time_point t = Clock::now();
        fractal::Volume v = fractal::buildVolume(fractal, volume, build);
        const double buildSeconds = secondsSince(t);
        for (double adaptivity : {0.0, 0.1, 0.3}) {
            mesh::MeshOptions options;
            options.adaptivity = adaptivity;
            options.normals = true;
            mesh::MeshTimes times;
            const mesh::Mesh m = mesh::meshVolume(v, options, &times);
            const std::string ply = dir + "/m.ply", stl = dir + "/m.stl";
            t = Clock::now();
            mesh::writeMesh(ply, m, "bench");
            const double plySeconds = secondsSince(t);
            t = Clock::now();
            mesh::writeMesh(stl, m, "bench");
            const double stlSeconds = secondsSince(t);
            const bool tight = mesh::meshStats(m).isWatertight();
            double commandSeconds = 0;
            if (command) {
                char size[64], adapt[32];
                std::snprintf(size, sizeof size, "volume.voxel_size=%.17g", 3.0 / n);
                std::snprintf(adapt, sizeof adapt, "%g", adaptivity);
                std::vector<std::string> args = {HAMILTON_EXECUTABLE, "mesh", std::string(HAMILTON_SOURCE_DIR) +
                                                 "/scenes/classic.toml", "--set", size, "--adaptivity", adapt,
                                                 "--normals", "--output", dir + "/cmd.ply"};
                if (memoryLimit > 0) {
                    args.push_back("--set");
                    args.push_back("volume.memory_limit=" + std::to_string(memoryLimit));
                }
                t = Clock::now();
                const ProgramResult r = runProgram(args);
                commandSeconds = secondsSince(t);
                if (r.status != 0) std::fprintf(stderr, "bench_mesh: hamilton mesh failed: %s\n", r.err.c_str());
            }
            std::printf("%6d %5.1f %8.2f %8.3f %8.3f %8.3f %9zu %9zu %8.1f %8.1f %7.2f %8.2f %8.2f %9.2f %6s\n", n,
                        adaptivity, buildSeconds, times.mesh, times.attributes, times.mesh / buildSeconds,
                        m.points.size(), m.triangles.size() + m.quads.size(), mib(ply), mib(stl), plySeconds,
                        stlSeconds, commandSeconds, commandSeconds / buildSeconds, tight ? "yes" : "NO");
            std::fflush(stdout);
        }
    }
    std::filesystem::remove_all(dir);
    return 0;
}
