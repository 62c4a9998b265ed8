// The escape mode's freeze radius (core/convention.h, escapeFreezeRadius): an orbit is
// iterated past the bailout R and frozen only past F, and the step that takes it past
// F must stay finite for every formula and every accepted fractal.power. Before F
// depended on the degree, every formula froze at 10⁶ and zn from n ≈ 25 on computed
// |z|^n up to 10^(6n): ∞, then ∞/∞ in the escape distance, read as deep inside.
//
// The analytic answer throughout: for c = 0, z ← z^n keeps |z_k| = r^(n^k) (r = |p|)
// and the running derivative |z'_k| = n^k r^(n^k − 1) (PowerFormula's, and exact for
// z²), so K_N is the ball of radius R^(1/n^N) and an orbit frozen at step m has
//     s = r (ln r − ln R / n^m),   1 ≤ m ≤ N,
// which lies in [r (ln r − ln R / n), r ln r] whatever F is.

#include "core/convention.h"
#include "fractal/formula.h"
#include "fractal/julia.h"
#include "fractal/julia_batch.h"
#include "fractal/volume.h"
#include "volume_testing.h"

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <string>
#include <vector>

using namespace hamilton;
using namespace hamilton::fractal;
using hamilton::fractal::testing::axisZeroCrossing;
using hamilton::fractal::testing::cube;
using hamilton::fractal::testing::culledMismatches;

namespace {

FractalParams znEscape(double power, int iterations = 10)
{
    FractalParams f;
    f.formula = Formula::Zn;
    f.power = power;
    f.surface = SurfaceMode::Escape;
    f.maxIterations = iterations;
    f.c = Quatd(0, 0, 0, 0);
    f.bailout = 4;
    return f;
}

/// The three kernels' escape distances of the points `p` (w = 0 slice): scalar
/// (iterateEscape), batched double, and batched float where needsDouble allows it
/// (NaN otherwise).
struct Values {
    std::vector<double> scalar, batched, batchedFloat;
};

Values evaluate(const FractalParams& f, const std::vector<Vec3d>& p)
{
    Values v;
    const KernelParams<double> kd = KernelParams<double>::make(f);
    const KernelParams<float> kf = KernelParams<float>::make(f);
    const bool useFloat = !needsDouble(f);
    for (size_t first = 0; first < p.size(); first += kBatchSize) {
        BatchPoints<double> in;
        BatchPoints<float> inF;
        for (int l = 0; l < kBatchSize; ++l) {
            const Vec3d q = first + l < p.size() ? p[first + l] : Vec3d(0.5, 0, 0);
            in.x[l] = q.x, in.y[l] = q.y, in.z[l] = q.z;
            inF.x[l] = float(q.x), inF.y[l] = float(q.y), inF.z[l] = float(q.z);
        }
        BatchResult<double> out;
        BatchResult<float> outF;
        evaluateBatch(kd, in, out);
        if (useFloat) evaluateBatch(kf, inF, outF);
        for (int l = 0; l < kBatchSize && first + l < p.size(); ++l) {
            v.scalar.push_back(escapeDistance(f, p[first + l]));
            v.batched.push_back(out.distance[l]);
            v.batchedFloat.push_back(useFloat ? double(outF.distance[l]) : std::nan(""));
        }
    }
    return v;
}

} // namespace

// The defect as found: n = 64, c = 0, p = 1.2 escapes at the first step (1.2^64 ≈
// 1.2·10^5), and the step after took |z|^64 to 10^324. Both kernels returned −∞.
TEST(FreezeRadius, Power64PointOnTheRealAxisReadsOutside)
{
    const FractalParams f = znEscape(64);
    const double r = 1.2, lo = r * (std::log(r) - std::log(4.0) / 64), hi = r * std::log(r);
    const Values v = evaluate(f, {Vec3d(r, 0, 0), Vec3d(-r, 0, 0), Vec3d(0, r, 0)});
    for (size_t i = 0; i < v.scalar.size(); ++i) {
        for (const double s : {v.scalar[i], v.batched[i]}) {
            EXPECT_TRUE(std::isfinite(s)) << "point " << i << ": " << s;
            // Frozen at some step m ≥ 1: s = r (ln r − ln R / 64^m), within rounding.
            EXPECT_GE(s, lo * (1 - 1e-12)) << "point " << i;
            EXPECT_LE(s, hi * (1 + 1e-12)) << "point " << i;
        }
    }
    // Here F = 10^(100/64) ≈ 36.5 < 1.2^64: frozen at m = 1.
    EXPECT_NEAR(v.scalar[0], lo, 1e-12 * lo);
}

// Every accepted power (2 … 64, and some real ones), points on six directions just
// outside and inside K_N = the ball of radius R^(1/n^N), for N = 1, 4, 10 and 20: in
// the scalar, batched double and (where needsDouble allows) batched float kernels,
// outside reads finite and positive, inside negative (−∞ allowed only where the orbit
// underflows to 0, deep inside: julia.h's degenerate orbit).
TEST(FreezeRadius, EveryPowerReadsTheUnitBallRight)
{
    std::vector<double> powers;
    for (int n = 2; n <= 64; ++n) powers.push_back(n);
    for (double n : {2.5, 3.07, 16.6, 16.7, 25.5, 63.9}) powers.push_back(n);
    const std::vector<Vec3d> directions = {{1, 0, 0},   {-1, 0, 0}, {0, 1, 0},
                                           {0, 0, -1}, {0.6, 0, 0.8}, {0.57735026918962573, 0.57735026918962573, 0.57735026918962573}};
    int floatChecked = 0, checked = 0;
    for (const double n : powers)
        for (const int iterations : {1, 4, 10, 20}) {
            const FractalParams f = znEscape(n, iterations);
            const double r0 = std::pow(4.0, std::pow(n, -double(iterations))); // ∂K_N
            // Outside: 10⁻⁶ beyond ∂K_N up to 2 beyond (where even the first step is
            // past F from n = 4 on); inside: 10⁻⁶ to 0.5 below it.
            std::vector<double> radii, insideRadii;
            for (double d : {1e-6, 1e-4, 1e-3, 0.01, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0}) radii.push_back(r0 + d);
            for (double d : {1e-6, 1e-4, 1e-2, 0.1, 0.5}) insideRadii.push_back(r0 - d);
            // On the negative real axis a real power keeps only |z|^n |cos nπ| (formula.h:
            // a real z has no imaginary unit to rotate into): the ball only for integer n.
            const bool integral = n == std::floor(n);
            std::vector<Vec3d> points;
            for (int inside = 0; inside < 2; ++inside)
                for (double r : inside ? insideRadii : radii)
                    for (const Vec3d& u : directions)
                        if (integral || u.x > -1) points.push_back(u * r);
            const size_t outsideCount = points.size() / (radii.size() + insideRadii.size()) * radii.size();
            const Values v = evaluate(f, points);
            const std::string what = "n " + std::to_string(n) + " N " + std::to_string(iterations);
            const bool useFloat = !needsDouble(f);
            for (size_t i = 0; i < points.size(); ++i) {
                const bool outside = i < outsideCount;
                const double r = length(points[i]);
                std::vector<double> values = {v.scalar[i], v.batched[i]};
                // Float holds r only to 6e-8 relative: skip the points nearer ∂K_N than that.
                if (useFloat && std::fabs(r - r0) > 1e-5) values.push_back(v.batchedFloat[i]);
                for (const double s : values) {
                    if (outside) {
                        EXPECT_TRUE(std::isfinite(s) && s > 0) << what << " r " << r << ": " << s;
                        // Frozen at some m ≤ N or not at all: r (ln r − ln R / n^m), m ≥ 1.
                        EXPECT_GE(s, r * (std::log(r) - std::log(4.0) / n) - 1e-4 * r) << what << " r " << r;
                    } else {
                        EXPECT_TRUE(s < 0) << what << " r " << r << ": " << s;
                    }
                }
                ++checked;
                floatChecked += useFloat;
            }
        }
    EXPECT_GT(checked, 10000);
    EXPECT_GT(floatChecked, 100); // z^2 … z^3.07 still run in float at small N
}

// No formula's last step can overflow: from |z| ≤ F the step reaches at most |z|^k +
// |c| ≤ F^k + |c|, and F^k ≤ 10^100 for every degree (the cap), with F ≥ 4 (the
// default bailout) for every accepted power.
TEST(FreezeRadius, TheCapHoldsForEveryDegree)
{
    for (double k = 2; k <= 64; k += 0.25) {
        const double freeze = escapeFreezeRadius(k);
        EXPECT_LE(k * std::log10(freeze), kEscapeFreezeDecades * (1 + 1e-15)) << k;
        EXPECT_LE(freeze, kEscapeFreezeRadius) << k;
        EXPECT_GE(freeze, 4.0) << k;
    }
    // z² and z³ keep 10⁶ (their volumes and pixels are unchanged), and so do the
    // hypercomplex functions, which no F bounds.
    for (const Formula formula : {Formula::Z2, Formula::Z3}) {
        FractalParams f;
        f.formula = formula;
        EXPECT_EQ(escapeFreezeRadius(f), 1e6);
        f.algebra = Algebra::Hypercomplex;
        EXPECT_EQ(escapeFreezeRadius(f), 1e6);
    }
    FractalParams e;
    e.algebra = Algebra::Hypercomplex;
    e.formula = Formula::Exp;
    EXPECT_EQ(escapeFreezeRadius(e), 1e6);
    EXPECT_EQ(escapeFreezeRadius(znEscape(16)), 1e6);
    EXPECT_NEAR(escapeFreezeRadius(znEscape(64)), std::pow(10.0, 100.0 / 64), 1e-12);
}

// A z^64 and a z^40 escape volume of c = 0 (the library's builder, culled): every
// active voxel finite, and every voxel of the box (active or not: a voxel whose value
// is −∞ is clamped to the inside background and not active) reads inside exactly
// within ∂K_N (r0 = R^(1/n^N), 1 + 10⁻¹⁶), up to one voxel; the zero crossing on every
// half axis lies at r0 within 0.1 voxel (s = r (ln r − ln R / n^m) is smooth across
// it, and trilinear along an axis is linear). Before, the shell where the last step
// overflowed (1.09 < |p| < 1.24 for n = 64, 1.25 < |p| < 1.41 for n = 40) read inside.
TEST(FreezeRadius, ZnEscapeVolumeIsFiniteAndTheBall)
{
    for (const double n : {40.0, 64.0}) {
        const FractalParams f = znEscape(n);
        const VolumeParams v = cube(96);
        const double h = v.voxelSize;
        const double r0 = std::pow(4.0, std::pow(n, -10.0));
        const Volume vol = buildVolume(f, v);
        size_t active = 0, nonFinite = 0;
        for (auto it = vol.surface->cbeginValueOn(); it; ++it, ++active)
            if (!std::isfinite(*it)) ++nonFinite;
        size_t wrong = 0, voxels = 0;
        auto acc = vol.surface->getConstAccessor();
        for (int x = -48; x <= 48; ++x)
            for (int y = -48; y <= 48; ++y)
                for (int z = -48; z <= 48; ++z, ++voxels) {
                    const double r = h * std::sqrt(double(x * x + y * y + z * z));
                    const float s = acc.getValue(openvdb::Coord(x, y, z));
                    if ((r > r0 + h && !(s > 0)) || (r < r0 - h && !(s < 0))) ++wrong;
                }
        EXPECT_GT(active, 10000u) << n;
        EXPECT_EQ(nonFinite, 0u) << n;
        EXPECT_EQ(wrong, 0u) << n << ": of " << voxels;
        for (int axis = 0; axis < 3; ++axis)
            for (int sign : {-1, 1})
                EXPECT_NEAR(axisZeroCrossing(vol, axis, sign), r0, 0.1 * h) << n << " axis " << axis << " sign " << sign;
    }
}

// The hypercomplex functions have no F that bounds their step (exp overflows from a
// component of about 710, far below 10⁶): an overflowing orbit is held at |z| = B =
// max^(1/4) with |z'| = B / ε (hypercomplex.h), so every escape-mode orbit frozen
// that way reads outside by a positive, vanishing value ε (ln B − ln R) in the scalar
// and batched kernels. Before, |z'| = B³ squared to ∞ and the value was 0 (the
// surface itself).
TEST(FreezeRadius, OverflowingFunctionOrbitsReadOutside)
{
    int held = 0;
    for (const Formula formula : {Formula::Exp, Formula::Sinh, Formula::Cosh, Formula::Pwr}) {
        FractalParams f;
        f.algebra = Algebra::Hypercomplex;
        f.formula = formula;
        f.exponent[0] = 40; // pwr: z^40 per component
        f.c = Quatd(0, 0, 0, 0);
        f.bailout = 4;
        f.surface = SurfaceMode::Escape;
        std::vector<Vec3d> points;
        for (double x = 0.05; x < 3; x += 0.01)
            for (double y : {0.0, 0.3}) points.push_back({x, y, 0});
        const Values v = evaluate(f, points);
        const double big = std::sqrt(std::sqrt(DBL_MAX));
        const double expected = DBL_EPSILON * (std::log(big) - std::log(4.0));
        for (size_t i = 0; i < points.size(); ++i) {
            const JuliaSample s = iterateEscape(slicePoint(f, points[i]), f);
            if (s.zNorm != big) continue; // not held
            ++held;
            EXPECT_NEAR(v.scalar[i], expected, 1e-6 * expected) << int(formula) << " at " << points[i];
            EXPECT_NEAR(v.batched[i], expected, 1e-6 * expected) << int(formula) << " at " << points[i];
        }
    }
    EXPECT_GT(held, 200);
}

// The culling bound follows the orbit of a block's centre with the kernels' freeze
// radius (culling.cpp), so it must still prove only what the dense build confirms:
// zn escape volumes of a c ≠ 0 set, at F = 10^(100/24) ≈ 1.5·10⁴ and 10^(100/64), culled
// and dense, hold the same active voxels and values (escape_test.cpp does z², z³).
TEST(FreezeRadius, ZnEscapeCulledEqualsDense)
{
    for (const double n : {24.0, 64.0}) {
        FractalParams f = znEscape(n);
        f.c = Quatd(-0.2, 0.4, 0.1, 0.05);
        const VolumeParams v = cube(96);
        BuildOptions dense;
        dense.dense = true;
        const Volume a = buildVolume(f, v), b = buildVolume(f, v, dense);
        size_t count = 0;
        EXPECT_EQ(culledMismatches(a, b, &count), 0u) << n;
        EXPECT_EQ(a.surface->activeVoxelCount(), b.surface->activeVoxelCount()) << n;
        EXPECT_GT(count, 10000u) << n;
        EXPECT_LT(a.stats.voxelEvaluations, b.stats.voxelEvaluations) << n; // the bound culls
    }
}
