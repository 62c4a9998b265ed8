/// \file bench_quat.cpp
/// Quaternion product, vector rotation by quaternion (the expanded form of q v q*
/// in quat.h's rotate, and the literal two-product form q v q* for comparison) and by
/// a 3×3 matrix, in float and double, over arrays of 4096 items so nothing is hoisted
/// out of the loop. Prints Google Benchmark's table, then ns per item and the ratio to
/// the matrix path of the same precision measured in the same run (CPU time; the
/// fastest of the repetitions when --benchmark_repetitions is given).
///
/// Usage: build/bench/bench_quat [Google Benchmark flags, e.g. --benchmark_repetitions=5]

#include "core/quat.h"
#include "core/rotation.h"

#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

using namespace hamilton;

namespace {

constexpr size_t kItems = 4096;

/// Inputs and outputs of one precision: random unit quaternions, their matrices and
/// random vectors (the matrices are precomputed: the matrix path times M v only).
template <typename T>
struct Arrays {
    std::vector<Quat<T>> a, b, outQ;
    std::vector<Mat3<T>> m;
    std::vector<Vec3<T>> v, outV;

    Arrays() : a(kItems), b(kItems), outQ(kItems), m(kItems), v(kItems), outV(kItems)
    {
        std::mt19937_64 rng(42);
        std::normal_distribution<double> g;
        for (size_t i = 0; i < kItems; ++i) {
            a[i] = normalize(Quat<T>(T(g(rng)), T(g(rng)), T(g(rng)), T(g(rng))));
            b[i] = normalize(Quat<T>(T(g(rng)), T(g(rng)), T(g(rng)), T(g(rng))));
            m[i] = toMatrix3(a[i]);
            v[i] = Vec3<T>(T(g(rng)), T(g(rng)), T(g(rng)));
        }
    }
};

template <typename T>
Arrays<T>& arrays()
{
    static Arrays<T> d;
    return d;
}

template <typename T>
void product(benchmark::State& state)
{
    Arrays<T>& d = arrays<T>();
    for (auto _ : state) {
        for (size_t i = 0; i < kItems; ++i) d.outQ[i] = d.a[i] * d.b[i];
        benchmark::DoNotOptimize(d.outQ.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(kItems));
}

template <typename T>
void rotateQuat(benchmark::State& state)
{
    Arrays<T>& d = arrays<T>();
    for (auto _ : state) {
        for (size_t i = 0; i < kItems; ++i) d.outV[i] = rotate(d.a[i], d.v[i]);
        benchmark::DoNotOptimize(d.outV.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(kItems));
}

template <typename T>
void rotateQuatTwoProducts(benchmark::State& state)
{
    Arrays<T>& d = arrays<T>();
    for (auto _ : state) {
        for (size_t i = 0; i < kItems; ++i) {
            d.outV[i] = (d.a[i] * Quat<T>::pure(d.v[i]) * conjugate(d.a[i])).vec();
        }
        benchmark::DoNotOptimize(d.outV.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(kItems));
}

template <typename T>
void rotateMatrix(benchmark::State& state)
{
    Arrays<T>& d = arrays<T>();
    for (auto _ : state) {
        for (size_t i = 0; i < kItems; ++i) d.outV[i] = d.m[i] * d.v[i];
        benchmark::DoNotOptimize(d.outV.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(kItems));
}

/// The console reporter, also keeping ns per item of every plain (non-aggregate) run.
class TableReporter : public benchmark::ConsoleReporter {
public:
    /// Plain (uncolored) console output, so the table reads well in logs.
    TableReporter() : benchmark::ConsoleReporter(OO_None) {}

    void ReportRuns(const std::vector<Run>& runs) override
    {
        for (const Run& r : runs) {
            if (r.run_type != Run::RT_Iteration || r.error_occurred) continue;
            // CPU time per iteration in the run's time unit (ns here): on a shared,
            // loaded machine it is less disturbed than wall time. With
            // --benchmark_repetitions=N the fastest repetition is kept.
            const double ns = r.GetAdjustedCPUTime() / double(kItems);
            const auto it = mNsPerItem.find(r.benchmark_name());
            if (it == mNsPerItem.end() || ns < it->second) mNsPerItem[r.benchmark_name()] = ns;
        }
        ConsoleReporter::ReportRuns(runs);
    }
    const std::map<std::string, double>& nsPerItem() const { return mNsPerItem; }

private:
    std::map<std::string, double> mNsPerItem;
};

} // namespace

BENCHMARK_TEMPLATE(product, float)->Name("product/float");
BENCHMARK_TEMPLATE(rotateQuat, float)->Name("rotate_quat/float");
BENCHMARK_TEMPLATE(rotateQuatTwoProducts, float)->Name("rotate_quat_2products/float");
BENCHMARK_TEMPLATE(rotateMatrix, float)->Name("rotate_matrix/float");
BENCHMARK_TEMPLATE(product, double)->Name("product/double");
BENCHMARK_TEMPLATE(rotateQuat, double)->Name("rotate_quat/double");
BENCHMARK_TEMPLATE(rotateQuatTwoProducts, double)->Name("rotate_quat_2products/double");
BENCHMARK_TEMPLATE(rotateMatrix, double)->Name("rotate_matrix/double");

int main(int argc, char** argv)
{
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    TableReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();

    const auto& ns = reporter.nsPerItem();
    std::printf("\n%-26s %12s %12s %16s\n", "operation (4096 items)", "float ns/op", "double ns/op",
                "ratio to matrix");
    for (const char* op : {"product", "rotate_quat", "rotate_quat_2products", "rotate_matrix"}) {
        double value[2] = {0, 0}, ratio[2] = {0, 0};
        const char* types[2] = {"float", "double"};
        for (int t = 0; t < 2; ++t) {
            const auto it = ns.find(std::string(op) + "/" + types[t]);
            const auto mt = ns.find(std::string("rotate_matrix/") + types[t]);
            if (it == ns.end()) continue;
            value[t] = it->second;
            ratio[t] = (mt != ns.end() && mt->second > 0) ? it->second / mt->second : 0.0;
        }
        std::printf("%-26s %12.3f %12.3f     %5.2f / %5.2f\n", op, value[0], value[1], ratio[0], ratio[1]);
    }
    std::printf("(ratio = ns/op divided by rotate_matrix ns/op of the same precision, float / double)\n");
    return 0;
}
