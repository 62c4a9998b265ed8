// The escape mode (fractal.surface = "escape", issue 8): the boundary of K_N as a
// level set of the linearised distance |z_N| ln(|z_N| / R) / |z'_N|.

#include "fractal/julia.h"
#include "fractal/julia_batch.h"
#include "fractal/volume.h"
#include "volume_testing.h"
#include "../core/quat_testing.h"

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

using namespace hamilton;
using namespace hamilton::fractal;
using hamilton::fractal::testing::axisZeroCrossing;
using hamilton::fractal::testing::cube;
using hamilton::fractal::testing::culledMismatches;
using hamilton::testing::nanMax;

namespace {

FractalParams escapeParams(const Quatd& c, double slice = 0, Formula formula = Formula::Z2)
{
    FractalParams f;
    f.c = c;
    f.slice = slice;
    f.formula = formula;
    f.surface = SurfaceMode::Escape;
    return f;
}

} // namespace

// c = 0: z_N = p^(2^N), |z'_N| = 2^N r^(2^N − 1), so s = r (ln r − ln R / 2^N) while
// the orbit stays below the freeze radius (r^(2^N) ≤ 1e6 up to N = 10: r ≤ 1.0136).
// Relative rounding as for the distance estimate: 32 N ε / |ln r − ln R / 2^N|.
// (Below r = 0.7, |z_N|² = r^2048 falls into the denormals and loses digits; such
// points are far inside, where the grid holds −band anyway.)
TEST(EscapeMode, UnitBallValueIsExact)
{
    const FractalParams f = escapeParams(Quatd(0, 0, 0, 0));
    const double lnR = std::log(4.0) / 1024.0;
    for (double r : {0.8, 0.9, 0.99, 0.999, 1.0005, 1.001, 1.0012, 1.0015, 1.002, 1.005, 1.01}) {
        const JuliaSample s = iterateEscape(Quatd(r, 0, 0, 0), f);
        const double expected = r * (std::log(r) - lnR);
        EXPECT_NEAR(s.distance, expected, 32.0 * 10 * DBL_EPSILON / std::fabs(std::log(r) - lnR) * std::fabs(expected))
            << r;
        EXPECT_EQ(s.distance < 0, r < std::pow(4.0, 1.0 / 1024)) << r;
    }
    // 0.5^1024 underflows to 0: a degenerate orbit, reported as deep inside.
    EXPECT_EQ(iterateEscape(Quatd(0.5, 0, 0, 0), f).distance, -std::numeric_limits<double>::infinity());
}

// The batched kernel (double and float) against iterateEscape.
TEST(EscapeMode, BatchedMatchesScalar)
{
    for (const Quatd& c : {Quatd(-0.291, -0.399, 0.339, 0.437), Quatd(-0.2, 0.8, 0, 0)}) {
        const FractalParams f = escapeParams(c, 0.1);
        const KernelParams<double> kd = KernelParams<double>::make(f);
        const KernelParams<float> kf = KernelParams<float>::make(f);
        std::mt19937_64 rng(3);
        std::uniform_real_distribution<double> u(-1.5, 1.5);
        double worstD = 0, worstF = 0;
        size_t mismatchF = 0, n = 0;
        for (int batch = 0; batch < 4096; ++batch) {
            BatchPoints<double> in;
            BatchPoints<float> inF;
            const double x0 = u(rng), y0 = u(rng), z0 = u(rng);
            for (int l = 0; l < kBatchSize; ++l) {
                inF.x[l] = float(x0 + 0.01 * (l >> 4));
                inF.y[l] = float(y0 + 0.01 * ((l >> 2) & 3));
                inF.z[l] = float(z0 + 0.01 * (l & 3));
                in.x[l] = inF.x[l], in.y[l] = inF.y[l], in.z[l] = inF.z[l];
            }
            BatchResult<double> out;
            BatchResult<float> outF;
            evaluateBatch(kd, in, out);
            evaluateBatch(kf, inF, outF);
            for (int l = 0; l < kBatchSize; ++l, ++n) {
                const JuliaSample s = iterateEscape(slicePoint(f, Vec3d(in.x[l], in.y[l], in.z[l])), f);
                ASSERT_EQ(out.escapeStep[l], s.escaped ? s.iterations : 0);
                const double scale = std::max(std::fabs(s.distance), 1e-3);
                worstD = nanMax(worstD, std::fabs(out.distance[l] - s.distance) / scale);
                if (double(outF.escapeStep[l]) != (s.escaped ? s.iterations : 0)) {
                    ++mismatchF;
                    continue;
                }
                if ((outF.distance[l] < 0) != (s.distance < 0) && std::fabs(s.distance) > 1e-4) ++mismatchF;
                worstF = nanMax(worstF, std::fabs(double(outF.distance[l]) - s.distance) / scale);
            }
        }
        std::printf("  c %g: double max rel %.3g, float max rel %.3g, float mismatches %zu of %zu\n", c.w, worstD,
                    worstF, mismatchF, n);
        EXPECT_LT(worstD, 1e-10);
        EXPECT_LT(worstF, 2e-3); // float rounding, as in the distance mode (measured: 1.6e-4)
        EXPECT_LE(mismatchF, n / 1000);
    }
}

// needsDouble's promise: where it leaves a set to the float kernel, the float kernel
// sees what the scalar double one sees, in both modes, for every formula of degree k,
// iteration count N and bailout R (before, its bound allowed |z'| 30 decades, where
// |z'|² already leaves the float range at 19, and the z³ escape volumes from N = 4 to
// 9 held shells of "inside" far outside the set: the NaN of ∞/∞).
TEST(EscapeMode, TheFloatKernelAgreesWhereverNeedsDoubleAllowsIt)
{
    const Quatd c(-0.291, -0.399, 0.339, 0.437);
    int floatCases = 0;
    for (const SurfaceMode mode : {SurfaceMode::Escape, SurfaceMode::Distance})
        for (const Formula formula : {Formula::Z2, Formula::Z3})
            for (const double bailout : {2.0, 4.0, 16.0})
                for (int n = 2; n <= 14; ++n) {
                    FractalParams f = escapeParams(c, 0.1, formula);
                    f.surface = mode;
                    f.bailout = bailout;
                    f.maxIterations = n;
                    if (needsDouble(f)) continue;
                    ++floatCases;
                    const KernelParams<float> kf = KernelParams<float>::make(f);
                    std::mt19937_64 rng(7);
                    std::uniform_real_distribution<double> u(-1.6, 1.6);
                    size_t wrong = 0, count = 0;
                    for (int batch = 0; batch < 256; ++batch) {
                        BatchPoints<float> in;
                        for (int l = 0; l < kBatchSize; ++l) {
                            in.x[l] = float(u(rng));
                            in.y[l] = float(u(rng));
                            in.z[l] = float(u(rng));
                        }
                        BatchResult<float> out;
                        evaluateBatch(kf, in, out);
                        for (int l = 0; l < kBatchSize; ++l, ++count) {
                            const Quatd p = slicePoint(f, Vec3d(in.x[l], in.y[l], in.z[l]));
                            const JuliaSample s = mode == SurfaceMode::Escape ? iterateEscape(p, f) : iterate(p, f);
                            const double d = mode == SurfaceMode::Escape ? s.distance : (s.escaped ? s.distance : -1.0);
                            // Clearly outside (beyond float rounding of the linearised
                            // distance) must read outside, finite.
                            if (d > 1e-3 && !(std::isfinite(out.distance[l]) && out.distance[l] > 0)) ++wrong;
                        }
                    }
                    EXPECT_EQ(wrong, 0u) << (formula == Formula::Z3 ? "z3" : "z2") << " N " << n << " R " << bailout
                                         << (mode == SurfaceMode::Escape ? " escape" : " distance") << ": " << wrong
                                         << " of " << count << " points outside read inside";
                }
    EXPECT_GT(floatCases, 10); // the float kernel is still chosen for the common sets
}

// K_N for c = 0 is the ball of radius R^(1/2^N) = 4^(1/1024) ≈ 1.001355: the zero
// crossing along every half axis lies there within 0.1 voxel.
TEST(EscapeMode, UnitBallZeroCrossingAtTheEscapeRadius)
{
    const FractalParams f = escapeParams(Quatd(0, 0, 0, 0));
    const VolumeParams v = cube(128);
    const double h = v.voxelSize;
    const double r0 = std::pow(4.0, 1.0 / 1024);
    const Volume vol = buildVolume(f, v);
    for (int axis = 0; axis < 3; ++axis)
        for (int sign : {-1, 1})
            EXPECT_NEAR(axisZeroCrossing(vol, axis, sign), r0, 0.1 * h) << "axis " << axis << " sign " << sign;
}

struct EscapeCase {
    const char* name;
    Quatd c;
    double slice;
    Formula formula;
};
void PrintTo(const EscapeCase& c, std::ostream* os) { *os << c.name; }

class EscapeCulledEqualsDense : public ::testing::TestWithParam<EscapeCase> {};

// The culling bound in escape mode is the distance mode's (volume.cpp) applied to
// s itself: s(p)/P ≥ band·h + L r and s(p)/P ≥ L_K r. Validated here.
TEST_P(EscapeCulledEqualsDense, At128)
{
    const EscapeCase& k = GetParam();
    const FractalParams f = escapeParams(k.c, k.slice, k.formula);
    const VolumeParams v = cube(128);
    BuildOptions dense;
    dense.dense = true;
    const Volume a = buildVolume(f, v), b = buildVolume(f, v, dense);
    size_t n = 0;
    EXPECT_EQ(culledMismatches(a, b, &n), 0u);
    EXPECT_EQ(a.surface->activeVoxelCount(), b.surface->activeVoxelCount());
    EXPECT_GT(n, 10000u);
    EXPECT_LT(a.stats.voxelEvaluations, b.stats.voxelEvaluations * 3 / 4);
}

INSTANTIATE_TEST_SUITE_P(Sets, EscapeCulledEqualsDense,
                         ::testing::Values(EscapeCase{"c0", Quatd(0, 0, 0, 0), 0.0, Formula::Z2},
                                           EscapeCase{"classic", Quatd(-0.291, -0.399, 0.339, 0.437), 0.0,
                                                      Formula::Z2},
                                           EscapeCase{"classicSlice", Quatd(-0.291, -0.399, 0.339, 0.437),
                                                      -0.25, Formula::Z2},
                                           EscapeCase{"cube", Quatd(-0.45, 0.3, 0.2, 0.1), 0.05, Formula::Z3}),
                         [](const ::testing::TestParamInfo<EscapeCase>& i) { return std::string(i.param.name); });
