// The batched kernel against the scalar reference kernel, on millions of points,
// and the vectorised logarithm against std::log.

#include "fractal/julia.h"
#include "fractal/julia_batch.h"
#include "../core/quat_testing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace hamilton;
using namespace hamilton::fractal;
using hamilton::testing::nanMax;

namespace {

/// Largest differences of a batched kernel against the scalar one over `count`
/// points of the cube [−1.5, 1.5]³ in 4³ clusters of spacing h (as the builder
/// evaluates them).
struct Comparison {
    size_t points = 0;
    size_t stepMismatches = 0;  ///< escape step differs (a point on a band boundary)
    double maxRelDistance = 0;  ///< |Δd| / max(|d|, 1e-3), where the steps agree
    double maxSmooth = 0;       ///< |Δ smooth count|, where the steps agree
};

template <typename T>
Comparison compare(const FractalParams& f, size_t count, double h, unsigned seed)
{
    const KernelParams<T> k = KernelParams<T>::make(f);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.5, 1.5);
    Comparison c;
    BatchPoints<T> in;
    BatchResult<T> out;
    for (size_t base = 0; base < count; base += kBatchSize) {
        const double x0 = u(rng), y0 = u(rng), z0 = u(rng);
        for (int l = 0; l < kBatchSize; ++l) {
            in.x[l] = T(x0 + h * (l >> 4));
            in.y[l] = T(y0 + h * ((l >> 2) & 3));
            in.z[l] = T(z0 + h * (l & 3));
        }
        evaluateBatch(k, in, out);
        for (int l = 0; l < kBatchSize; ++l) {
            const JuliaSample s = sample(f, Vec3d(double(in.x[l]), double(in.y[l]), double(in.z[l])));
            ++c.points;
            const int step = s.escaped ? s.iterations : 0;
            if (int(out.escapeStep[l]) != step) {
                ++c.stepMismatches;
                continue;
            }
            const double d = signedDistance(s, f.bailout);
            const double db = double(out.distance[l]);
            // Equal infinities (deep inside) agree; any other infinity or NaN on
            // either side gives a NaN or infinite error, which fails the bound.
            if (db != d) {
                const double rel = std::fabs(db - d) / std::max(std::fabs(d), 1e-3);
                c.maxRelDistance = nanMax(c.maxRelDistance, rel);
            }
            c.maxSmooth = nanMax(c.maxSmooth, std::fabs(double(out.smoothIterations[l]) - s.smoothIterations));
        }
    }
    std::printf("  %zu points: %zu step mismatches, max |Δd|/d %.3g, max |Δsmooth| %.3g\n", c.points,
                c.stepMismatches, c.maxRelDistance, c.maxSmooth);
    return c;
}

FractalParams classic()
{
    FractalParams f;
    f.c = Quatd(-0.291, -0.399, 0.339, 0.437);
    return f;
}

} // namespace

// Double lanes perform the scalar kernel's operations in its order; only the FMA
// contraction of the AVX2 clone rounds differently (≤ 1 ulp per operation), and
// ten iterations amplify that by at most |z'| ~ 1e4 near the set: 1e-16 · 1e4 · a
// margin of 1e2 gives 1e-10 (measured: 4e-12). A point whose |z| lands within rounding of R may
// escape one step apart: allowed for 1 in 1e5 points.
TEST(BatchedKernel, DoubleMatchesScalarOnMillionsOfPoints)
{
    const size_t n = size_t(1) << 21;
    const Comparison c = compare<double>(classic(), n, 3.0 / 512, 1);
    EXPECT_LE(c.stepMismatches, n / 100000);
    EXPECT_LT(c.maxRelDistance, 1e-10);
    EXPECT_LT(c.maxSmooth, 1e-10);
}

TEST(BatchedKernel, DoubleMatchesScalarForCubeAndRotatedSlice)
{
    FractalParams f = classic();
    f.formula = Formula::Z3;
    f.c = Quatd(-0.45, 0.3, 0.2, 0.1);
    f.sliceLeft = Quatd(std::cos(0.3), std::sin(0.3), 0, 0);
    f.sliceRight = Quatd(std::cos(0.2), 0, 0, std::sin(0.2));
    f.slice = 0.1;
    const size_t n = size_t(1) << 19;
    const Comparison c = compare<double>(f, n, 3.0 / 512, 2);
    EXPECT_LE(c.stepMismatches, n / 100000 + 1);
    EXPECT_LT(c.maxRelDistance, 1e-10);
    EXPECT_LT(c.maxSmooth, 1e-10);
}

// Float lanes (what the builder uses) against the double reference: float rounds
// at 6e-8, amplified as above to ~1e-4 at the worst points near the set; we allow
// 2e-3 (0.002 voxel at a distance of one voxel; measured: 2.4e-4); step mismatches
// happen where |z| is within float rounding of R (1 in 1e3 points allowed).
TEST(BatchedKernel, FloatMatchesScalarWithinFloatPrecision)
{
    const size_t n = size_t(1) << 21;
    const Comparison c = compare<float>(classic(), n, 3.0 / 512, 3);
    EXPECT_LE(c.stepMismatches, n / 1000);
    EXPECT_LT(c.maxRelDistance, 2e-3);
    EXPECT_LT(c.maxSmooth, 2e-3);
}

// The vectorised logf against std::log over 40 octaves: Cephes logf is accurate
// to about 2 ulp.
TEST(BatchedKernel, LogArrayMatchesStdLog)
{
    std::vector<float> x, y;
    for (float v = 1e-6f; v < 1e6f; v *= 1.0001f) x.push_back(v);
    y.resize(x.size());
    logArray(x.data(), y.data(), int(x.size()));
    double worst = 0;
    for (size_t i = 0; i < x.size(); ++i) {
        const double ref = std::log(double(x[i]));
        const double ulp = std::max(std::fabs(double(std::nextafter(float(ref), 1e30f)) - double(float(ref))),
                                    double(std::numeric_limits<float>::denorm_min()));
        worst = nanMax(worst, std::fabs(double(y[i]) - ref) / ulp);
    }
    std::printf("  worst error %.2f ulp over %zu values\n", worst, x.size());
    EXPECT_LT(worst, 3.0);
    const float special[4] = {0.0f, std::numeric_limits<float>::infinity(), -1.0f, 1.0f};
    float r[4];
    logArray(special, r, 4);
    EXPECT_EQ(r[0], -std::numeric_limits<float>::infinity());
    EXPECT_EQ(r[1], std::numeric_limits<float>::infinity());
    EXPECT_TRUE(std::isnan(r[2]));
    EXPECT_EQ(r[3], 0.0f);
}
