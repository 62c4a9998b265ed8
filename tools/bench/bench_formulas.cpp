// bench_formulas: every formula of fractal/formula.h and fractal/hypercomplex.h (issue
// 26): orbits per second of the batched kernel (evaluateBatch, in the precision the
// volume builder picks: needsDouble) on points uniform in [-1.5, 1.5]^3, and the wall
// time of a volume build of the cube [-1.5, 1.5]^3 at --size voxels across (512 for
// the polynomial formulas; the hypercomplex functions have no culling bound, so their
// build evaluates every voxel and is timed at --function-size, default 128).
//
//   build/bench/bench_formulas [--size 512] [--function-size 128] [--batches 4000]
//                              [--only NAME] [--threads 2]
//
// NAME is the printed label (e.g. "hyper z2"). Lines: label, orbits/s (million),
// build seconds and the build's size.

#include "core/params.h"
#include "fractal/formula.h"
#include "fractal/julia_batch.h"
#include "fractal/volume.h"
#include "util/parallel.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

using namespace hamilton;
using namespace hamilton::fractal;

namespace {

struct Case {
    std::string label;
    FractalParams f;
};

std::vector<Case> cases()
{
    std::vector<Case> v;
    const auto add = [&](const std::string& label, Algebra a, Formula fn, Quatd c) {
        FractalParams f;
        f.algebra = a;
        f.formula = fn;
        f.c = c;
        if (fn == Formula::Zn) f.power = 4.0;
        if (fn == Formula::Pwr) f.exponent[0] = 2.5, f.exponent[1] = 0.3;
        v.push_back({label, f});
    };
    const Quatd classic(-0.291, -0.399, 0.339, 0.437);
    add("quat z2", Algebra::Quaternion, Formula::Z2, classic);
    add("quat z3", Algebra::Quaternion, Formula::Z3, Quatd(-0.45, 0.3, 0.2, 0.1));
    add("quat zn (n = 4)", Algebra::Quaternion, Formula::Zn, Quatd(-0.6, 0.3, 0.35, 0.2));
    const Quatd scene(-0.56, 0.425, 0.325, -0.44); // scenes/hypercomplex.toml
    add("hyper z2", Algebra::Hypercomplex, Formula::Z2, scene);
    add("hyper z3", Algebra::Hypercomplex, Formula::Z3, Quatd(-0.2, 0.55, 0.1, -0.1));
    const std::pair<const char*, Formula> fns[] = {
        {"exp", Formula::Exp},     {"reciprocal", Formula::Reciprocal}, {"sin", Formula::Sin},
        {"asin", Formula::Asin},   {"sinh", Formula::Sinh},             {"asinh", Formula::Asinh},
        {"cos", Formula::Cos},     {"acos", Formula::Acos},             {"cosh", Formula::Cosh},
        {"acosh", Formula::Acosh}, {"tan", Formula::Tan},               {"atan", Formula::Atan},
        {"tanh", Formula::Tanh},   {"atanh", Formula::Atanh},           {"ln", Formula::Ln},
        {"pwr", Formula::Pwr}};
    for (const auto& [name, fn] : fns)
        add(std::string("hyper ") + name, Algebra::Hypercomplex, fn, Quatd(0.3, 0.2, 0.1, 0.05));
    return v;
}

template <typename T>
double orbitsPerSecond(const FractalParams& f, int batches)
{
    const KernelParams<T> k = KernelParams<T>::make(f);
    std::mt19937_64 rng(26);
    std::uniform_real_distribution<double> u(-1.5, 1.5);
    std::vector<BatchPoints<T>> in(64);
    for (BatchPoints<T>& b : in)
        for (int l = 0; l < kBatchSize; ++l) b.x[l] = T(u(rng)), b.y[l] = T(u(rng)), b.z[l] = T(u(rng));
    BatchResult<T> out;
    double sink = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < batches; ++i) {
        evaluateBatch(k, in[size_t(i) % in.size()], out);
        sink += double(out.distance[i % kBatchSize]);
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (sink == 12345.678) std::puts(""); // keeps the loop
    return double(batches) * kBatchSize / s;
}

VolumeParams cube(int voxels)
{
    VolumeParams v;
    v.boundsMin = {-1.5, -1.5, -1.5};
    v.boundsMax = {1.5, 1.5, 1.5};
    v.voxelSize = 3.0 / voxels;
    return v;
}

} // namespace

int main(int argc, char** argv)
{
    int size = 512, functionSize = 128, batches = 4000, threads = 2;
    std::string only;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "bench_formulas: %s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--size") size = std::atoi(next().c_str());
        else if (a == "--function-size") functionSize = std::atoi(next().c_str());
        else if (a == "--batches") batches = std::atoi(next().c_str());
        else if (a == "--threads") threads = std::atoi(next().c_str());
        else if (a == "--only") only = next();
        else {
            std::fprintf(stderr, "bench_formulas: unknown option %s\n", a.c_str());
            return 2;
        }
    }
    ThreadLimit limit(threads);
    // Warm-up (threads, first touch of the allocator's memory), untimed: otherwise the
    // first case pays it (1.4 s against 0.3 s for the classic set at 512³).
    (void)buildVolume(FractalParams{}, cube(256));
    std::printf("%-18s %8s %14s %10s %8s\n", "formula", "kernel", "Morbits/s", "build s", "size");
    for (const Case& c : cases()) {
        if (!only.empty() && c.label != only) continue;
        const bool dbl = needsDouble(c.f);
        const double ops = dbl ? orbitsPerSecond<double>(c.f, batches) : orbitsPerSecond<float>(c.f, batches);
        const int n = formulaIsPolynomial(c.f) ? size : functionSize;
        const auto t0 = std::chrono::steady_clock::now();
        const Volume vol = buildVolume(c.f, cube(n));
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("%-18s %8s %14.2f %10.2f %5d^3\n", c.label.c_str(), dbl ? "double" : "float", ops / 1e6, s, n);
        std::fflush(stdout);
    }
    return 0;
}
