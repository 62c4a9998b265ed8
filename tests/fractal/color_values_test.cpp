// The color values of the volume (issue 15): the orbit trap of the scalar and
// batched kernels against orbits iterated by hand, the trap leaving the other
// results bitwise unchanged, the smooth count's interior value, the default range of
// `iterations` against an independent enumeration of the voxels and against the
// built grids themselves, and the VDB round trip of the `orbit_trap` grid and the
// range metadata.

#include "fractal/julia.h"
#include "fractal/julia_batch.h"
#include "fractal/volume.h"
#include "util/parallel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <vector>

using namespace hamilton;
using namespace hamilton::fractal;

namespace {

FractalParams zeroC(int maxIterations)
{
    FractalParams f;
    f.c = Quatd(0, 0, 0, 0);
    f.maxIterations = maxIterations;
    return f;
}

OrbitTrap pointTrap(const Quatd& point)
{
    OrbitTrap t;
    t.point = point;
    return t;
}

OrbitTrap planeTrap(const Quatd& point, const Quatd& unitNormal)
{
    OrbitTrap t;
    t.isPlane = true;
    t.point = point;
    t.normal = unitNormal;
    return t;
}

/// The batched kernel's trap at one point (all 64 lanes hold it), in T.
template <typename T>
double batchTrap(const FractalParams& f, const OrbitTrap& trap, const Vec3d& p)
{
    KernelParams<T> k = KernelParams<T>::make(f);
    k.setTrap(trap);
    BatchPoints<T> in;
    for (int l = 0; l < kBatchSize; ++l) {
        in.x[l] = T(p.x);
        in.y[l] = T(p.y);
        in.z[l] = T(p.z);
    }
    BatchResult<T> out;
    evaluateBatch(k, in, out);
    return double(out.orbitTrap[0]);
}

struct HandCase {
    const char* what;
    FractalParams f;
    OrbitTrap trap;
    Vec3d p;
    double expected;
};

/// Orbits iterated by hand (c = 0: z_k = p^(2^k)).
std::vector<HandCase> handCases()
{
    std::vector<HandCase> cases;
    // p = 0.9, never escapes in 3 steps: |z_k| = 0.81, 0.6561, 0.43046721; the last is the minimum.
    cases.push_back({"point trap, interior orbit", zeroC(3), pointTrap(Quatd(0, 0, 0, 0)), {0.9, 0, 0}, 0.43046721});
    // p = 1.5: z₁ = 2.25, z₂ = 5.0625 > 4 escapes at step 2; the minimum is |z₁|.
    cases.push_back({"point trap, escaping orbit", zeroC(10), pointTrap(Quatd(0, 0, 0, 0)), {1.5, 0, 0}, 2.25});
    // p = 0.5 i: z₁ = −0.25, z₂ = 0.0625, z₃ = 0.00390625, all real; the plane Re z = 0.
    cases.push_back({"plane trap Re z = 0", zeroC(3), planeTrap(Quatd(0, 0, 0, 0), Quatd(1, 0, 0, 0)),
                     {0, 0.5, 0}, 0.00390625});
    // c = 0.5, p = 0: z = 0.5, 0.75, 1.0625; distances to the point 1: 0.5, 0.25, 0.0625.
    FractalParams half = zeroC(3);
    half.c = Quatd(0.5, 0, 0, 0);
    cases.push_back({"point trap at 1, c = 0.5", half, pointTrap(Quatd(1, 0, 0, 0)), {0, 0, 0}, 0.0625});
    // The same orbit against the plane w = 0.9 (point (0.9, 0, 0, 0), normal 1):
    // |0.5 − 0.9| = 0.4, |0.75 − 0.9| = 0.15, |1.0625 − 0.9| = 0.1625: the minimum is 0.15.
    cases.push_back({"plane trap w = 0.9, c = 0.5", half, planeTrap(Quatd(0.9, 0, 0, 0), Quatd(1, 0, 0, 0)),
                     {0, 0, 0}, 0.15});
    return cases;
}

} // namespace

TEST(OrbitTrap, ScalarKernelMatchesOrbitsIteratedByHand)
{
    for (const HandCase& c : handCases()) {
        const JuliaSample s = sample(c.f, c.p, &c.trap);
        EXPECT_NEAR(s.orbitTrap, c.expected, 1e-15) << c.what;
    }
}

TEST(OrbitTrap, BatchedKernelMatchesOrbitsIteratedByHand)
{
    for (const HandCase& c : handCases()) {
        EXPECT_NEAR(batchTrap<double>(c.f, c.trap, c.p), c.expected, 1e-15) << c.what;
        // float: a few ulps of values ≤ 2.25 (the orbit's rounding, squared).
        EXPECT_NEAR(batchTrap<float>(c.f, c.trap, c.p), c.expected, 1e-6 * std::max(1.0, c.expected)) << c.what;
    }
}

TEST(OrbitTrap, AskingForATrapLeavesTheOtherResultsBitwiseUnchanged)
{
    // The classic set over a 4³ block of points near its surface, in both precisions
    // and both surface modes: distance, smooth count and escape step are the same bits.
    for (const SurfaceMode mode : {SurfaceMode::Distance, SurfaceMode::Escape}) {
        FractalParams f;
        f.surface = mode;
        KernelParams<float> plain = KernelParams<float>::make(f);
        KernelParams<float> trapped = plain;
        trapped.setTrap(planeTrap(Quatd(0.1, 0.2, 0, 0), Quatd(0.5, 0.5, 0.5, 0.5)));
        BatchPoints<float> in;
        for (int l = 0; l < kBatchSize; ++l) {
            in.x[l] = 0.3f + 0.01f * float(l % 4);
            in.y[l] = -0.2f + 0.013f * float((l / 4) % 4);
            in.z[l] = 0.1f + 0.017f * float(l / 16);
        }
        BatchResult<float> a, b;
        evaluateBatch(plain, in, a);
        evaluateBatch(trapped, in, b);
        EXPECT_EQ(std::memcmp(a.distance, b.distance, sizeof a.distance), 0);
        EXPECT_EQ(std::memcmp(a.smoothIterations, b.smoothIterations, sizeof a.smoothIterations), 0);
        EXPECT_EQ(std::memcmp(a.escapeStep, b.escapeStep, sizeof a.escapeStep), 0);
        // and the scalar kernel's trap agrees with the batched one at each point.
        const OrbitTrap t = planeTrap(Quatd(0.1, 0.2, 0, 0), Quatd(0.5, 0.5, 0.5, 0.5));
        for (int l = 0; l < kBatchSize; ++l) {
            const JuliaSample s = mode == SurfaceMode::Escape
                                      ? iterateEscape(slicePoint(f, Vec3d(in.x[l], in.y[l], in.z[l])), f, &t)
                                      : sample(f, Vec3d(in.x[l], in.y[l], in.z[l]), &t);
            EXPECT_NEAR(b.orbitTrap[l], s.orbitTrap, 1e-4 * std::max(1.0, s.orbitTrap)) << "lane " << l;
        }
    }
}

/// The distances and escape steps of the batches of `in` with and without the
/// smooth count (KernelParams::smoothCount): bitwise the same.
template <typename T>
void expectSmoothCountLeavesTheRest(KernelParams<T> k, const std::vector<BatchPoints<T>>& in)
{
    KernelParams<T> without = k;
    without.smoothCount = false;
    for (const BatchPoints<T>& batch : in) {
        BatchResult<T> a, b;
        evaluateBatch(k, batch, a);
        evaluateBatch(without, batch, b);
        ASSERT_EQ(std::memcmp(a.distance, b.distance, sizeof a.distance), 0);
        ASSERT_EQ(std::memcmp(a.escapeStep, b.escapeStep, sizeof a.escapeStep), 0);
    }
}

TEST(SmoothCount, LeavingItOutLeavesDistanceAndEscapeStepBitwiseUnchanged)
{
    // The builder leaves the smooth count out when no iterations grid is built (the
    // RGBA + Z sweep's frames): the surface must be the same bits. Random points about
    // the set (escaping at every step, or never), both precisions, both surface modes,
    // z² and z³.
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.3, 1.3);
    std::vector<BatchPoints<float>> inF(40);
    std::vector<BatchPoints<double>> inD(40);
    int escaped = 0, inside = 0;
    for (std::size_t b = 0; b < inF.size(); ++b)
        for (int l = 0; l < kBatchSize; ++l) {
            const double x = u(rng), y = u(rng), z = u(rng);
            inF[b].x[l] = float(x), inF[b].y[l] = float(y), inF[b].z[l] = float(z);
            inD[b].x[l] = x, inD[b].y[l] = y, inD[b].z[l] = z;
            (sample(FractalParams{}, Vec3d(x, y, z)).escaped ? escaped : inside)++;
        }
    EXPECT_GT(escaped, 100);
    EXPECT_GT(inside, 100);
    for (const SurfaceMode mode : {SurfaceMode::Distance, SurfaceMode::Escape})
        for (const Formula formula : {Formula::Z2, Formula::Z3}) {
            FractalParams f;
            f.surface = mode;
            f.formula = formula;
            expectSmoothCountLeavesTheRest(KernelParams<float>::make(f), inF);
            expectSmoothCountLeavesTheRest(KernelParams<double>::make(f), inD);
        }
}

TEST(SmoothCount, InteriorValueIsTheLimitAtTheBoundaryOfKN)
{
    // c = 0: z_N = p^(2^N), ∂K_N is the sphere r = R^(1/2^N). Just outside, the point
    // escapes at step N with |z_N| → R, so μ → N + 1; inside it is N + 1 by definition.
    const FractalParams f = zeroC(10);
    const double rN = std::pow(4.0, 1.0 / 1024.0);
    const JuliaSample inside = sample(f, {rN * (1 - 1e-9), 0, 0});
    const JuliaSample outside = sample(f, {rN * (1 + 1e-9), 0, 0});
    EXPECT_FALSE(inside.escaped);
    EXPECT_TRUE(outside.escaped);
    EXPECT_EQ(inside.smoothIterations, 11.0);
    EXPECT_NEAR(outside.smoothIterations, 11.0, 1e-5);
}

TEST(ValueRange, DefaultRangeOfIterationsMatchesAnEnumerationOfTheVoxels)
{
    // c = 0 at 64 voxels across: every voxel centre p with r = |p| has, by hand,
    //   escaping (r^(2^N) > R): s = ½ r ln r − ε,  μ = 1 − log₂(ln r / ln R) (n cancels),
    //   not escaping:           s = min(e, 0) − ε, e = r (ln r − ln R / 2^N),  μ = N + 1.
    // The range is the 2nd and 98th percentiles of μ interpolated linearly to each
    // crossing of s = 0 along a lattice edge between two active voxels (|s| < 3h) of
    // one leaf (8³, aligned to multiples of 8).
    openvdb::initialize();
    const FractalParams f = zeroC(10);
    VolumeParams v;
    v.voxelSize = 3.0 / 64;
    const Volume vol = buildVolume(f, v);
    const double h = v.voxelSize, eps = f.epsilonFor(h), lnR = std::log(4.0);
    const auto valueAt = [&](const openvdb::Coord& c, double* mu) {
        const double r = length(Vec3d(c.x() * h, c.y() * h, c.z() * h));
        const bool escapes = 1024.0 * std::log(r) > lnR;
        *mu = escapes ? 1.0 - std::log2(std::log(r) / lnR) : 11.0;
        return escapes ? 0.5 * r * std::log(r) - eps : std::min(r * (std::log(r) - lnR / 1024.0), 0.0) - eps;
    };
    std::vector<double> mu;
    const openvdb::CoordBBox box = indexBoundsFor(v);
    for (auto it = box.begin(); it; ++it) {
        const openvdb::Coord c = *it;
        double m0, m1;
        const double s0 = valueAt(c, &m0);
        for (int a = 0; a < 3; ++a) {
            if ((c[a] & 7) == 7) continue; // the edge leaves the leaf
            openvdb::Coord d = c;
            d[a] += 1;
            const double s1 = valueAt(d, &m1);
            if (!(std::fabs(s0) < 3 * h && std::fabs(s1) < 3 * h) || (s0 < 0) == (s1 < 0)) continue;
            mu.push_back(m0 + s0 / (s0 - s1) * (m1 - m0));
        }
    }
    ASSERT_GT(mu.size(), 1000u);
    std::sort(mu.begin(), mu.end());
    const auto at = [&](double q) { return mu[size_t(q * double(mu.size() - 1) + 0.5)]; };
    // The kernel works in float: a voxel whose |s| is within rounding of h may fall on
    // the other side, which moves a percentile by at most a neighbouring value.
    EXPECT_NEAR(vol.iterationsRange.low, at(0.02), 0.02);
    EXPECT_NEAR(vol.iterationsRange.high, at(0.98), 0.02);
    EXPECT_TRUE(vol.orbitTrapRange.isEmpty()); // no trap asked for
    EXPECT_EQ(vol.orbitTrap, nullptr);
}

namespace {

/// The 2nd and 98th percentiles (ranks rounded as grid_assembly.cpp) of `grid`'s
/// values at the crossings of s = 0 along the lattice edges between two active
/// voxels of one leaf of `surface`, found by walking every active voxel of the built
/// grids (what the builder computed before it collected them while evaluating).
ValueRange crossingRangeOfGrids(const openvdb::FloatGrid& surface, const openvdb::FloatGrid& grid)
{
    std::vector<float> values;
    const auto sAcc = surface.getConstAccessor();
    const auto vAcc = grid.getConstAccessor();
    for (auto it = surface.cbeginValueOn(); it; ++it) {
        const openvdb::Coord c = it.getCoord();
        for (int a = 0; a < 3; ++a) {
            if ((c[a] & 7) == 7) continue; // the edge leaves the leaf
            openvdb::Coord d = c;
            d[a] += 1;
            if (!sAcc.isValueOn(d)) continue;
            const float s0 = *it, s1 = sAcc.getValue(d);
            if ((s0 < 0) == (s1 < 0)) continue;
            const float v0 = vAcc.getValue(c), v1 = vAcc.getValue(d);
            const float t = s0 / (s0 - s1);
            const float value = v0 + t * (v1 - v0);
            if (std::isfinite(value)) values.push_back(value);
        }
    }
    ValueRange r;
    if (values.empty()) return r;
    std::sort(values.begin(), values.end());
    const auto at = [&](double q) {
        return double(values[std::min(values.size() - 1, size_t(q * double(values.size() - 1) + 0.5))]);
    };
    r.low = at(0.02);
    r.high = at(0.98);
    return r;
}

} // namespace

TEST(ValueRange, RangesAreThoseOfTheBuiltGridsForAnyThreadCount)
{
    // The leaves collect their crossings on whichever thread evaluates them; the
    // percentiles must be exactly those of the finished grids, however many threads.
    FractalParams f; // the classic set
    VolumeParams v;
    v.voxelSize = 3.0 / 128;
    BuildOptions options;
    options.orbitTrap = pointTrap(Quatd(0.1, 0, 0, 0));
    for (int threads : {1, 2, 7}) {
        SCOPED_TRACE(threads);
        const ThreadLimit limit(threads);
        const Volume vol = buildVolume(f, v, options);
        ASSERT_NE(vol.iterations, nullptr);
        ASSERT_NE(vol.orbitTrap, nullptr);
        const ValueRange it = crossingRangeOfGrids(*vol.surface, *vol.iterations);
        const ValueRange trap = crossingRangeOfGrids(*vol.surface, *vol.orbitTrap);
        ASSERT_FALSE(it.isEmpty());
        ASSERT_FALSE(trap.isEmpty());
        EXPECT_EQ(vol.iterationsRange.low, it.low);
        EXPECT_EQ(vol.iterationsRange.high, it.high);
        EXPECT_EQ(vol.orbitTrapRange.low, trap.low);
        EXPECT_EQ(vol.orbitTrapRange.high, trap.high);
    }
}

TEST(ValueRange, OrbitTrapGridAndRangesSurviveTheVdbRoundTrip)
{
    openvdb::initialize();
    FractalParams f; // the classic set
    VolumeParams v;
    v.voxelSize = 3.0 / 64;
    BuildOptions options;
    options.orbitTrap = pointTrap(Quatd(0, 0, 0, 0));
    const Volume vol = buildVolume(f, v, options);
    ASSERT_NE(vol.orbitTrap, nullptr);
    ASSERT_FALSE(vol.orbitTrapRange.isEmpty());
    ASSERT_FALSE(vol.iterationsRange.isEmpty());
    // The grid holds the scalar kernel's trap at its active voxels (float kernel: 1e-4).
    int checked = 0;
    for (auto it = vol.orbitTrap->cbeginValueOn(); it && checked < 500; ++it, ++checked) {
        const openvdb::Coord c = it.getCoord();
        const JuliaSample s = sample(f, Vec3d(c.x() * v.voxelSize, c.y() * v.voxelSize, c.z() * v.voxelSize),
                                     &*options.orbitTrap);
        ASSERT_NEAR(*it, s.orbitTrap, 1e-4 * std::max(1.0, s.orbitTrap)) << c;
    }
    EXPECT_EQ(checked, 500);
    EXPECT_EQ(vol.orbitTrap->activeVoxelCount(), vol.surface->activeVoxelCount());

    const std::filesystem::path dir = std::filesystem::temp_directory_path() / "hamilton_color_values";
    std::filesystem::create_directories(dir);
    const std::string path = (dir / "trap.vdb").string();
    VdbMetadata meta;
    meta.fractal = f;
    meta.volume = v;
    writeVdb(path, vol, meta);
    const Volume back = readVdb(path);
    ASSERT_NE(back.orbitTrap, nullptr);
    EXPECT_EQ(back.orbitTrap->getName(), "orbit_trap");
    EXPECT_EQ(back.orbitTrap->activeVoxelCount(), vol.orbitTrap->activeVoxelCount());
    // Stored as half floats (vdb_io.cpp): each value the nearest half of its float.
    for (auto it = vol.orbitTrap->cbeginValueOn(); it; ++it)
        ASSERT_EQ(back.orbitTrap->tree().getValue(it.getCoord()), float(openvdb::math::half(*it)));
    EXPECT_EQ(back.iterationsRange.low, vol.iterationsRange.low);
    EXPECT_EQ(back.iterationsRange.high, vol.iterationsRange.high);
    EXPECT_EQ(back.orbitTrapRange.low, vol.orbitTrapRange.low);
    EXPECT_EQ(back.orbitTrapRange.high, vol.orbitTrapRange.high);
    std::filesystem::remove_all(dir);
}
