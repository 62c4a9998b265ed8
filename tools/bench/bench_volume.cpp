// bench_volume: the fractal volume builder and the batched kernel (issue 3).
//
//   build/bench/bench_volume [--max 2048] [--repeat 3] [--no-dense]
//
// For the classic set (c = (−0.291, −0.399, 0.339, 0.437), w = 0, N = 10) over
// [−1.5, 1.5]³ at 256³ .. --max voxels: build time (best of --repeat, two builds at
// 2048³; no file write) and the time of the first build at each size, which also
// pays the page faults of memory the process maps for the first time (compare
// first with first and best with best: one cold 2048³ build against the best of
// three at 512³ overstated the growth exponent), peak memory (growth of getrusage
// ru_maxrss across the first build of that size, and OpenVDB memUsage of the three
// grids), active voxels, voxel evaluations, and the dense build (every voxel
// evaluated) in the same run where it fits (256³, 512³). Then the time-growth
// exponents from 512³ up, and the kernel: points per second on one core, batched
// (float, 8 lanes) against the scalar reference
// (double), and the batched kernel's flop rate against the core's peak.

#include "fractal/julia.h"
#include "fractal/julia_batch.h"
#include "util/parallel.h"
#include "fractal/volume.h"

#include "bench_rusage.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

using namespace hamilton;
using namespace hamilton::fractal;

namespace {

double cpuMHz()
{
    std::ifstream in("/proc/cpuinfo");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("cpu MHz", 0) == 0) return std::atof(line.c_str() + line.find(':') + 1);
    return 0;
}

FractalParams classic()
{
    FractalParams f;
    f.c = Quatd(-0.291, -0.399, 0.339, 0.437);
    return f;
}

VolumeParams cube(int n)
{
    VolumeParams v;
    v.voxelSize = 3.0 / n;
    return v;
}

struct Row {
    int n = 0;
    double seconds = 0, cpu = 0, rssMiB = 0, gridMiB = 0, estimateMiB = 0;
    double firstSeconds = 0, firstCpu = 0; ///< the first build at this size (memory not yet mapped)
    size_t active = 0, evaluations = 0, leaves = 0;
    double denseSeconds = 0;
    size_t denseEvaluations = 0;
};

/// Clusters of 4³ points (spacing h) near the classic set, as the builder evaluates them.
std::vector<BatchPoints<float>> nearSurfaceBatches(int count, double h)
{
    const FractalParams f = classic();
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1.5, 1.5);
    std::vector<BatchPoints<float>> batches;
    while (int(batches.size()) < count) {
        const Vec3d p(u(rng), u(rng), u(rng));
        const JuliaSample s = sample(f, p);
        if (s.escaped && s.distance > 8 * h) continue; // builder culls these
        BatchPoints<float> b;
        for (int l = 0; l < kBatchSize; ++l) {
            b.x[l] = float(p.x + h * (l >> 4));
            b.y[l] = float(p.y + h * ((l >> 2) & 3));
            b.z[l] = float(p.z + h * (l & 3));
        }
        batches.push_back(b);
    }
    return batches;
}

void kernelBenchmark()
{
    const FractalParams f = classic();
    const int count = 8192; // 524288 points
    const std::vector<BatchPoints<float>> batches = nearSurfaceBatches(count, 3.0 / 512);
    const KernelParams<float> k = KernelParams<float>::make(f);
    ThreadLimit one(1);
    BatchResult<float> out;
    // Executed lane-iterations: every lane runs until the last lane of its batch stops.
    double laneIterations = 0, pointIterations = 0;
    for (const BatchPoints<float>& b : batches) {
        evaluateBatch(k, b, out);
        float worst = 0;
        for (int l = 0; l < kBatchSize; ++l) {
            const float n = out.escapeStep[l] > 0 ? out.escapeStep[l] : float(f.maxIterations);
            worst = std::max(worst, n);
            pointIterations += n;
        }
        laneIterations += double(worst) * kBatchSize;
    }
    double bestBatched = 1e30, bestScalar = 1e30;
    for (int rep = 0; rep < 5; ++rep) {
        auto t0 = std::chrono::steady_clock::now();
        for (const BatchPoints<float>& b : batches) {
            evaluateBatch(k, b, out);
            benchmark::DoNotOptimize(out.distance[0]);
        }
        auto t1 = std::chrono::steady_clock::now();
        for (const BatchPoints<float>& b : batches)
            for (int l = 0; l < kBatchSize; ++l) {
                const JuliaSample s = sample(f, Vec3d(b.x[l], b.y[l], b.z[l]));
                benchmark::DoNotOptimize(s.distance);
            }
        auto t2 = std::chrono::steady_clock::now();
        bestBatched = std::min(bestBatched, std::chrono::duration<double>(t1 - t0).count());
        bestScalar = std::min(bestScalar, std::chrono::duration<double>(t2 - t1).count());
    }
    const double points = double(count) * kBatchSize;
    // Flops per z² iteration: z' ← (z + z) z': 4 + 16 + 12; z ← z² + c: 7 + 7;
    // |z|²: 4 + 3. Total 53 (selects and compares not counted).
    const double flopsPerIteration = 53;
    const double gflops = laneIterations * flopsPerIteration / bestBatched * 1e-9;
    const double mhz = cpuMHz();
    // AVX2 + FMA: two 8-wide FMA pipes = 32 flops per cycle (16 without FMA).
    const double peak = mhz * 1e6 * 32 * 1e-9;
    std::printf("\nkernel, one core, %zu points in 4x4x4 clusters near the set (h = 3/512):\n", size_t(points));
    std::printf("  mean iterations per point %.2f, executed per lane %.2f (SIMD efficiency %.0f%%)\n",
                pointIterations / points, laneIterations / points, 100.0 * pointIterations / laneIterations);
    std::printf("  batched (float, AVX2 clone)  %7.1f Mpoints/s\n", points / bestBatched * 1e-6);
    std::printf("  scalar  (double reference)   %7.1f Mpoints/s\n", points / bestScalar * 1e-6);
    std::printf("  batched / scalar             %7.2fx\n", bestScalar / bestBatched);
    std::printf("  batched flop rate            %7.1f GFlop/s = %.0f%% of the FMA peak %.1f GFlop/s "
                "(%.0f MHz x 32 flops/cycle), %.0f%% of the non-FMA peak\n",
                gflops, 100 * gflops / peak, peak, mhz, 200 * gflops / peak);
}

} // namespace

int main(int argc, char** argv)
{
    int maxN = 2048, repeat = 3;
    bool dense = true;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--max") && i + 1 < argc) maxN = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--no-dense")) dense = false;
        else {
            std::fprintf(stderr, "usage: bench_volume [--max 2048] [--repeat 3] [--no-dense]\n");
            return 2;
        }
    }
    const FractalParams f = classic();
    std::printf("bench_volume: classic set over [-1.5, 1.5]^3, %d threads, best of %d\n", threadCount(), repeat);
    std::printf("%6s %9s %9s %9s %10s %9s %9s %12s %12s %8s %10s %8s\n", "voxels", "build s", "cpu s", "first s",
                "rss MiB", "grids MiB",
                "est MiB", "active", "evaluations", "eval/act", "dense s", "speedup");
    std::vector<Row> rows;
    for (int n = 256; n <= maxN; n *= 2) {
        Row r;
        r.n = n;
        const VolumeParams v = cube(n);
        r.estimateMiB = double(estimateVolumeBytes(f, v)) / (1 << 20);
        const double rss0 = bench::peakRssMiB();
        r.seconds = r.cpu = 1e30;
        // 2048^3: two builds (the first, and one on memory the allocator already holds).
        for (int rep = 0; rep < (n >= 2048 ? std::min(repeat, 2) : repeat); ++rep) {
            const double c0 = bench::cpuSeconds();
            const Volume vol = buildVolume(f, v);
            r.cpu = std::min(r.cpu, bench::cpuSeconds() - c0);
            if (rep == 0) {
                r.firstSeconds = vol.stats.seconds;
                r.firstCpu = bench::cpuSeconds() - c0;
                r.rssMiB = bench::peakRssMiB() - rss0;
                r.gridMiB = double(vol.stats.memoryBytes) / (1 << 20);
                r.active = vol.stats.activeVoxels;
                r.evaluations = vol.stats.voxelEvaluations;
                r.leaves = vol.stats.leafCount;
            }
            r.seconds = std::min(r.seconds, vol.stats.seconds);
        }
        if (dense && n <= 512) {
            BuildOptions o;
            o.dense = true;
            const Volume vol = buildVolume(f, v, o);
            r.denseSeconds = vol.stats.seconds;
            r.denseEvaluations = vol.stats.voxelEvaluations;
        }
        std::printf("%5d^3 %9.3f %9.3f %9.3f %10.1f %9.1f %9.1f %12zu %12zu %8.2f", n, r.seconds, r.cpu, r.firstSeconds,
                    r.rssMiB, r.gridMiB,
                    r.estimateMiB, r.active, r.evaluations, double(r.evaluations) / double(r.active));
        if (r.denseSeconds > 0) std::printf(" %10.3f %7.1fx\n", r.denseSeconds, r.denseSeconds / r.seconds);
        else std::printf(" %10s %8s\n", "-", "-");
        std::fflush(stdout);
        rows.push_back(r);
    }
    std::printf("(build s: wall clock, best of the builds at that size; cpu s: user + system CPU of the build, all "
                "threads, best; first s: wall clock of the first build at that size, which also pays the page faults "
                "of memory the process has not used before; rss MiB: growth of ru_maxrss during the first build at "
                "that size; grids MiB: memUsage of surface + density + iterations)\n");
    for (size_t i = 0; i < rows.size(); ++i)
        for (size_t j = i + 1; j < rows.size(); ++j)
            if (rows[i].n >= 512)
                std::printf("growth %d^3 -> %d^3: wall time resolution^%.2f, cpu time ^%.2f, active voxels ^%.2f\n",
                            rows[i].n, rows[j].n,
                            std::log(rows[j].seconds / rows[i].seconds) / std::log(double(rows[j].n) / rows[i].n),
                            std::log(rows[j].cpu / rows[i].cpu) / std::log(double(rows[j].n) / rows[i].n),
                            std::log(double(rows[j].active) / rows[i].active) / std::log(double(rows[j].n) / rows[i].n));
    // Like for like: first builds against first builds (each maps new memory).
    for (size_t i = 0; i < rows.size(); ++i)
        for (size_t j = i + 1; j < rows.size(); ++j)
            if (rows[i].n >= 512)
                std::printf("growth %d^3 -> %d^3, first builds: wall time resolution^%.2f, cpu time ^%.2f\n", rows[i].n,
                            rows[j].n,
                            std::log(rows[j].firstSeconds / rows[i].firstSeconds) /
                                std::log(double(rows[j].n) / rows[i].n),
                            std::log(rows[j].firstCpu / rows[i].firstCpu) / std::log(double(rows[j].n) / rows[i].n));
    // Issue 8: the escape mode (boundary of K_N) against the distance mode, same run.
    std::printf("\nescape mode (fractal.surface = \"escape\") against distance mode, best of %d:\n", repeat);
    for (int n = 512; n <= std::min(maxN, 1024); n *= 2) {
        FractalParams e = f;
        e.surface = SurfaceMode::Escape;
        double best[2] = {1e30, 1e30}, cpu[2] = {1e30, 1e30};
        size_t active[2] = {0, 0}, evals[2] = {0, 0};
        for (int rep = 0; rep < repeat; ++rep)
            for (int m = 0; m < 2; ++m) {
                const double c0 = bench::cpuSeconds();
                const Volume vol = buildVolume(m ? e : f, cube(n));
                cpu[m] = std::min(cpu[m], bench::cpuSeconds() - c0);
                best[m] = std::min(best[m], vol.stats.seconds);
                active[m] = vol.stats.activeVoxels;
                evals[m] = vol.stats.voxelEvaluations;
            }
        std::printf("  %4d^3  distance %.3f s (cpu %.3f s, %zu active, %zu evaluations)  escape %.3f s (cpu %.3f s, "
                    "%zu active, %zu evaluations)  escape/distance %.2fx (cpu %.2fx)\n",
                    n, best[0], cpu[0], active[0], evals[0], best[1], cpu[1], active[1], evals[1],
                    best[1] / best[0], cpu[1] / cpu[0]);
    }
    kernelBenchmark();
    return 0;
}
