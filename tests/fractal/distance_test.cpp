// The distance estimate: exact for c = 0, and a usable bound near the classic set.

#include "fractal/julia.h"
#include "fractal/julia_batch.h"
#include "../core/quat_testing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <vector>

using namespace hamilton;
using namespace hamilton::fractal;
using hamilton::testing::nanMax;
using hamilton::testing::nanMin;

namespace {

Vec3d randomDirection(std::mt19937_64& rng)
{
    std::normal_distribution<double> n;
    Vec3d v(n(rng), n(rng), n(rng));
    return normalize(v);
}

} // namespace

// With c = 0, z_n = p^(2^n) and |z'_n| = 2^n |p|^(2^n − 1), so d = ½ r ln r whichever
// step the point escapes at. Rounding: each squaring adds one rounding to the
// relative error of |z| and doubles what came before, so ln|z_n| = 2^n ln r carries
// a relative error of about n ε / ln r; we allow 32 n ε / ln r.
TEST(DistanceEstimate, UnitBallIsExactAtEveryEscapeStep)
{
    FractalParams f;
    f.c = Quatd(0, 0, 0, 0);
    f.maxIterations = 40;
    std::mt19937_64 rng(7);
    std::set<int> steps;
    for (double r : {1.001, 1.003, 1.01, 1.03, 1.1, 1.3, 1.5, 1.9, 2.5, 3.0, 5.0}) {
        for (double w : {0.0, 0.3}) {
            for (int trial = 0; trial < 20; ++trial) {
                // A 4D point of norm r: a 3D point and the slice w.
                const double r3 = std::sqrt(r * r - w * w);
                f.slice = w;
                const Vec3d p = randomDirection(rng) * r3;
                const JuliaSample s = sample(f, p);
                ASSERT_TRUE(s.escaped) << r;
                steps.insert(s.iterations);
                const double expected = 0.5 * r * std::log(r);
                const double tol = 32.0 * s.iterations * DBL_EPSILON / std::log(r) * expected;
                EXPECT_NEAR(s.distance, expected, tol) << "r " << r << " w " << w << " step " << s.iterations;
            }
        }
    }
    // Steps 1 (r = 5) to 11 (r = 1.001) were all exercised.
    EXPECT_GE(steps.size(), 8u);
    EXPECT_EQ(*steps.begin(), 1);
    EXPECT_EQ(*steps.rbegin(), 11);
}

// The same identity through the batched kernels (double and float).
TEST(DistanceEstimate, UnitBallThroughTheBatchedKernels)
{
    FractalParams f;
    f.c = Quatd(0, 0, 0, 0);
    f.maxIterations = 40;
    const KernelParams<double> kd = KernelParams<double>::make(f);
    const KernelParams<float> kf = KernelParams<float>::make(f);
    BatchPoints<double> in;
    BatchResult<double> out;
    BatchPoints<float> inF;
    BatchResult<float> outF;
    std::mt19937_64 rng(8);
    for (int l = 0; l < kBatchSize; ++l) {
        const double r = 1.05 + 0.03 * l; // 1.05 .. 2.94
        const Vec3d p = randomDirection(rng) * r;
        in.x[l] = p.x, in.y[l] = p.y, in.z[l] = p.z;
        inF.x[l] = float(p.x), inF.y[l] = float(p.y), inF.z[l] = float(p.z);
    }
    evaluateBatch(kd, in, out);
    evaluateBatch(kf, inF, outF);
    for (int l = 0; l < kBatchSize; ++l) {
        const double r = length(Vec3d(in.x[l], in.y[l], in.z[l]));
        const double n = out.escapeStep[l];
        ASSERT_GT(n, 0);
        const double expected = 0.5 * r * std::log(r);
        EXPECT_NEAR(out.distance[l], expected, 32.0 * n * DBL_EPSILON / std::log(r) * expected);
        const double rf = length(Vec3d(double(inF.x[l]), double(inF.y[l]), double(inF.z[l])));
        const double expectedF = 0.5 * rf * std::log(rf);
        EXPECT_NEAR(outF.distance[l], expectedF, 32.0 * n * FLT_EPSILON / std::log(rf) * expectedF);
    }
}

// Near the classic set (w = 0, N = 10) the estimate d is compared with the true
// distance D to the non-escaping set K_N, found by sampling K_N on a lattice of
// spacing g = 3/160 (the sampled distance is within g √3 / 2 of the distance to
// the sampled part of K_N). For 400 points with d in [0.05, 0.3] (2.7 to 16
// lattice spacings away) we measured d / D in [0.23, 0.69]: d underestimates,
// as a distance bound for sphere tracing and culling should. The test asserts
// the documented range [0.1, 1.0]: d never exceeds the true distance there.
TEST(DistanceEstimate, IsAUsableBoundNearTheClassicSet)
{
    FractalParams f;
    f.c = Quatd(-0.291, -0.399, 0.339, 0.437);
    const int n = 160;
    const double g = 3.0 / n;
    const KernelParams<float> k = KernelParams<float>::make(f);
    std::vector<Vec3d> inside;
    BatchPoints<float> in;
    BatchResult<float> out;
    const size_t total = size_t(n) * n * n;
    for (size_t base = 0; base < total; base += kBatchSize) {
        for (int l = 0; l < kBatchSize; ++l) {
            const size_t idx = base + l;
            in.x[l] = float(-1.5 + g * (0.5 + double(idx / (n * n))));
            in.y[l] = float(-1.5 + g * (0.5 + double((idx / n) % n)));
            in.z[l] = float(-1.5 + g * (0.5 + double(idx % n)));
        }
        evaluateBatch(k, in, out);
        for (int l = 0; l < kBatchSize; ++l)
            if (out.escapeStep[l] == 0.0f) inside.emplace_back(in.x[l], in.y[l], in.z[l]);
    }
    ASSERT_GT(inside.size(), 1000u);

    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(-1.5, 1.5);
    double lo = 1e9, hi = 0;
    int tested = 0;
    while (tested < 400) {
        const Vec3d p(u(rng), u(rng), u(rng));
        const JuliaSample s = sample(f, p);
        if (!s.escaped || s.distance < 0.05 || s.distance > 0.3) continue;
        double best2 = 1e30;
        for (const Vec3d& q : inside) {
            const Vec3d d = q - p;
            best2 = std::min(best2, dot(d, d));
        }
        const double ratio = s.distance / std::sqrt(best2);
        lo = nanMin(lo, ratio);
        hi = nanMax(hi, ratio);
        ++tested;
    }
    std::printf("  d / D over %d points near the classic set: [%.3f, %.3f] (%zu samples of K_N)\n", tested, lo,
                hi, inside.size());
    EXPECT_GE(lo, 0.1);
    EXPECT_LE(hi, 1.0);
}
