#pragma once
/// \file bench_process.h
/// Timing whole processes for the benchmarks (bench_commands, bench_render,
/// bench_batch): a command run without a shell (util/process.h: fork and exec, its
/// output captured), its wall-clock time from fork to exit, the CPU time of the
/// child (getrusage RUSAGE_CHILDREN), and the best and median of several runs; the
/// machine's load average, which every figure is printed with.

#include "util/process.h"

#include "bench_rusage.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <string>
#include <vector>

namespace hamilton::bench {

/// One run of a command.
struct ProcessRun {
    double wall = 0;     ///< seconds, fork to exit
    double cpu = 0;      ///< CPU seconds of the child (user + system)
    int status = -1;     ///< exit status (128 + signal when killed; 127: not started)
    std::string out, err; ///< what it printed
};

/// Runs `args` (args[0] looked up in PATH) and times it. A program that cannot be
/// started has status 127 and the reason in `err`.
inline ProcessRun runTimed(const std::vector<std::string>& args)
{
    ProcessRun run;
    const double cpu0 = cpuSeconds(RUSAGE_CHILDREN);
    const auto start = std::chrono::steady_clock::now();
    try {
        ProgramResult r = runProgram(args);
        run.status = r.status;
        run.out = std::move(r.out);
        run.err = std::move(r.err);
    } catch (const std::exception& e) {
        run.status = 127;
        run.err = e.what();
    }
    run.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    run.cpu = cpuSeconds(RUSAGE_CHILDREN) - cpu0;
    return run;
}

/// True when `program` runs (`program --version` exits 0; POV-Ray, vdb_render).
inline bool isInstalled(const std::string& program, const std::string& versionFlag = "--version")
{
    return runTimed({program, versionFlag}).status != 127;
}

/// The runs of one command: best and median wall and CPU times.
struct Timings {
    std::vector<double> wall, cpu;
    void add(const ProcessRun& r)
    {
        wall.push_back(r.wall);
        cpu.push_back(r.cpu);
    }
    int count() const { return int(wall.size()); }
    static double best(std::vector<double> v) { return v.empty() ? -1 : *std::min_element(v.begin(), v.end()); }
    static double median(std::vector<double> v)
    {
        if (v.empty()) return -1;
        std::sort(v.begin(), v.end());
        const std::size_t n = v.size();
        return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    }
    double bestWall() const { return best(wall); }
    double medianWall() const { return median(wall); }
    double bestCpu() const { return best(cpu); }
};

/// "/proc/loadavg"'s first three figures ("1.02 0.87 0.66").
inline std::string loadAverage()
{
    std::ifstream in("/proc/loadavg");
    std::string a, b, c;
    in >> a >> b >> c;
    return a + " " + b + " " + c;
}

} // namespace hamilton::bench
