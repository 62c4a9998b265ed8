// The volume builder: culled equals dense, thread-count invariance, the c = 0 ball's
// zero crossing, signs, bad parameters, the memory guard.

#include "fractal/volume.h"

#include "util/error.h"
#include "fractal/julia.h"
#include "util/parallel.h"
#include "volume_testing.h"
#include "../core/quat_testing.h"

#include <gtest/gtest.h>
#include <openvdb/tools/Interpolation.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

using namespace hamilton;
using namespace hamilton::fractal;
using hamilton::fractal::testing::axisZeroCrossing;
using hamilton::fractal::testing::cube;
using hamilton::testing::nanMax;
using hamilton::testing::nanMin;

namespace {

const Quatd kClassic(-0.291, -0.399, 0.339, 0.437);

/// Every active voxel of `a` is active in `b` with the same value, and vice versa;
/// returns the number of active voxels compared.
size_t expectSameActive(const openvdb::FloatGrid& a, const openvdb::FloatGrid& b, const char* what)
{
    size_t n = 0, bad = 0;
    auto acc = b.getConstAccessor();
    for (auto it = a.cbeginValueOn(); it; ++it) {
        ++n;
        float v;
        if (!acc.probeValue(it.getCoord(), v) || v != *it) {
            if (++bad <= 5)
                ADD_FAILURE() << what << ": voxel " << it.getCoord() << " is " << *it << " in one build, "
                              << (acc.isValueOn(it.getCoord()) ? "" : "inactive ") << v << " in the other";
        }
    }
    EXPECT_EQ(bad, 0u) << what;
    EXPECT_EQ(a.activeVoxelCount(), b.activeVoxelCount()) << what;
    return n;
}

} // namespace

struct CullCase {
    const char* name;
    Quatd c;
    double slice;
    Formula formula;
    Quatd left{1, 0, 0, 0};
    Algebra algebra = Algebra::Quaternion;
};

void PrintTo(const CullCase& c, std::ostream* os) { *os << c.name; }

class CulledEqualsDense : public ::testing::TestWithParam<CullCase> {};

// The culling bound (volume.cpp) is validated here: the culled build must have
// exactly the active voxels, values and iteration counts of the dense build.
TEST_P(CulledEqualsDense, At128)
{
    const CullCase& k = GetParam();
    FractalParams f;
    f.c = k.c;
    f.slice = k.slice;
    f.formula = k.formula;
    f.sliceLeft = k.left;
    f.algebra = k.algebra;
    const VolumeParams v = cube(128);
    BuildOptions dense;
    dense.dense = true;
    const Volume a = buildVolume(f, v);
    const Volume b = buildVolume(f, v, dense);
    const size_t n = expectSameActive(*a.surface, *b.surface, "surface");
    expectSameActive(*b.surface, *a.surface, "surface (dense in culled)");
    expectSameActive(*a.iterations, *b.iterations, "iterations");
    EXPECT_GT(n, 10000u) << "the set should have a surface in the box";
    // Culling did work: fewer evaluations than voxels (at 128³ the band is a
    // large part of the box; 512³ evaluates 11% of the voxels, see bench_volume).
    EXPECT_EQ(b.stats.voxelEvaluations, size_t(128) * 128 * 128);
    EXPECT_LT(a.stats.voxelEvaluations, b.stats.voxelEvaluations * 3 / 4);
    // Interior signs agree after the flood fill (sample a lattice).
    auto accA = a.surface->getConstAccessor();
    auto accB = b.surface->getConstAccessor();
    size_t mismatched = 0;
    for (int i = -64; i < 64; i += 3)
        for (int j = -64; j < 64; j += 3)
            for (int l = -64; l < 64; l += 3) {
                const openvdb::Coord ijk(i, j, l);
                if ((accA.getValue(ijk) < 0) != (accB.getValue(ijk) < 0)) ++mismatched;
            }
    EXPECT_EQ(mismatched, 0u);
}

INSTANTIATE_TEST_SUITE_P(
    Sets, CulledEqualsDense,
    ::testing::Values(CullCase{"c0", Quatd(0, 0, 0, 0), 0.0, Formula::Z2},
                      CullCase{"classic", kClassic, 0.0, Formula::Z2},
                      CullCase{"classicSlice", kClassic, 0.3, Formula::Z2},
                      CullCase{"dendrite", Quatd(-0.2, 0.8, 0, 0), -0.1, Formula::Z2},
                      CullCase{"cube", Quatd(-0.45, 0.3, 0.2, 0.1), 0.05, Formula::Z3},
                      CullCase{"rotated", Quatd(-0.2, 0.6, 0.2, 0.2), 0.1, Formula::Z2,
                               Quatd(std::cos(0.4), 0, std::sin(0.4), 0)},
                      // The hypercomplex sqr and cube keep the quaternion bound (with
                      // z'₀ = √2, |z'| bounds the operator norm, hypercomplex.h): validated here.
                      CullCase{"hyperSqr", Quatd(-0.5, 0.4, 0.1, 0.05), 0.0, Formula::Z2, Quatd(1, 0, 0, 0),
                               Algebra::Hypercomplex},
                      CullCase{"hyperCube", Quatd(-0.2, 0.55, 0.1, -0.1), 0.1, Formula::Z3, Quatd(1, 0, 0, 0),
                               Algebra::Hypercomplex}),
    [](const ::testing::TestParamInfo<CullCase>& i) { return std::string(i.param.name); });

TEST(Volume, SameForOneThreadAndAllThreads)
{
    FractalParams f;
    f.c = kClassic;
    f.slice = 0.1;
    const VolumeParams v = cube(128);
    Volume one, all, seven;
    {
        ThreadLimit limit(1);
        ASSERT_EQ(threadCount(), 1);
        one = buildVolume(f, v);
    }
    all = buildVolume(f, v);
    {
        // More threads than cores: a different split of the work. The limit alone only
        // caps TBB (its default arena has one slot per core: one thread on a one-core
        // runner); an arena of seven slots gets the seven.
        ThreadLimit limit(7);
        tbb::task_arena arena(7);
        arena.execute([&] { seven = buildVolume(f, v); });
    }
    for (const Volume* other : {&all, &seven}) {
        expectSameActive(*one.surface, *other->surface, "surface");
        expectSameActive(*other->surface, *one.surface, "surface");
        expectSameActive(*one.iterations, *other->iterations, "iterations");
        expectSameActive(*one.density, *other->density, "density");
        EXPECT_EQ(one.stats.voxelEvaluations, other->stats.voxelEvaluations);
        EXPECT_EQ(one.surface->tree().leafCount(), other->surface->tree().leafCount());
    }
}

// The leaves are filled from a per-thread scratch buffer by one copy: every value of
// a leaf (the inactive −band inside and +band outside included) and every value
// mask must be those of a build with the other grids switched off, and the
// iterations leaves must hold, at their inactive voxels, the kernel's smooth count
// where the voxel was evaluated (the renderer's trilinear gather reads them, issue 15)
// and 0 where its 4³ sub-block was culled.
TEST(Volume, LeafBuffersAreCompleteAndIndependentOfTheOtherGrids)
{
    FractalParams f;
    f.c = kClassic;
    const VolumeParams v = cube(96);
    const Volume full = buildVolume(f, v);
    BuildOptions o;
    o.buildDensity = false;
    o.buildIterations = false;
    const Volume bare = buildVolume(f, v, o);
    ASSERT_TRUE(full.iterations);
    EXPECT_FALSE(bare.iterations);
    EXPECT_FALSE(bare.density);
    const float band = float(v.band * v.voxelSize);
    size_t leaves = 0, inside = 0, outside = 0, evaluated = 0;
    for (auto it = full.surface->tree().cbeginLeaf(); it; ++it) {
        ++leaves;
        const auto* other = bare.surface->tree().probeConstLeaf(it->origin());
        ASSERT_NE(other, nullptr) << it->origin();
        EXPECT_TRUE(it->getValueMask() == other->getValueMask()) << it->origin();
        const auto* iter = full.iterations->tree().probeConstLeaf(it->origin());
        ASSERT_NE(iter, nullptr) << it->origin();
        EXPECT_TRUE(iter->getValueMask() == it->getValueMask()) << it->origin();
        for (openvdb::Index n = 0; n < it->SIZE; ++n) {
            ASSERT_EQ(it->getValue(n), other->getValue(n)) << it->origin() << " offset " << n;
            if (it->isValueOn(n)) {
                EXPECT_LT(std::fabs(it->getValue(n)), band);
            } else {
                if (const float mu = iter->getValue(n); mu != 0.0f) {
                    // The float kernel against the scalar one: 2e-3 where the escape
                    // steps agree (kernel_test), μ continuous where they do not.
                    const openvdb::Coord c = iter->offsetToGlobalCoord(n);
                    const double h = v.voxelSize;
                    ASSERT_NEAR(mu, sample(f, Vec3d(c.x() * h, c.y() * h, c.z() * h)).smoothIterations, 0.05) << c;
                    ++evaluated;
                }
                ASSERT_EQ(std::fabs(it->getValue(n)), band) << it->origin() << " offset " << n;
                (it->getValue(n) < 0 ? inside : outside) += 1;
            }
        }
    }
    EXPECT_EQ(leaves, bare.surface->tree().leafCount());
    EXPECT_EQ(full.iterations->tree().leafCount(), leaves);
    EXPECT_GT(inside, 0u);
    EXPECT_GT(outside, 0u);
    EXPECT_GT(evaluated, 0u);
}

// c = 0: the set is the unit ball and d = ½ r ln r, so the ε surface is the sphere
// of radius r0 with ½ r0 ln r0 = ε. Along each half axis the grid's values at
// consecutive voxels change sign once; linear interpolation between them (what
// trilinear sampling gives on an axis) puts the zero within 0.1 voxel of r0.
TEST(Volume, UnitBallZeroCrossingOnEveryAxis)
{
    FractalParams f;
    f.c = Quatd(0, 0, 0, 0);
    for (double epsilonVoxels : {0.5, 1.5}) {
        const VolumeParams v = cube(128);
        const double h = v.voxelSize;
        f.epsilon = epsilonVoxels * h;
        double r0 = 1.0 + 2 * f.epsilon; // Newton on ½ r ln r = ε
        for (int i = 0; i < 50; ++i) r0 -= (0.5 * r0 * std::log(r0) - f.epsilon) / (0.5 * (std::log(r0) + 1));
        const Volume vol = buildVolume(f, v);
        for (int axis = 0; axis < 3; ++axis)
            for (int sign : {-1, 1})
                EXPECT_NEAR(axisZeroCrossing(vol, axis, sign), r0, 0.1 * h)
                    << "axis " << axis << " sign " << sign << " epsilon " << epsilonVoxels << " voxels";
    }
}

// Signs everywhere, not only in the band: voxel centres that never escape (with an
// interior distance below −h, so float and double agree) are negative, voxels far
// outside hold the positive background; the grid's corners are outside and, for
// c = 0, the centre is inside. This also checks the flood fill of interior tiles.
TEST(Volume, SignsInsideOutsideCornersAndCentre)
{
    for (const Quatd& c : {Quatd(0, 0, 0, 0), kClassic}) {
        FractalParams f;
        f.c = c;
        const VolumeParams v = cube(128);
        const double h = v.voxelSize;
        const Volume vol = buildVolume(f, v);
        const float bg = float(v.band * h);
        auto acc = vol.surface->getConstAccessor();
        const openvdb::CoordBBox box = vol.indexBounds;
        EXPECT_EQ(box, openvdb::CoordBBox(openvdb::Coord(-64), openvdb::Coord(63)));
        for (int i = 0; i < 8; ++i) {
            const openvdb::Coord corner((i & 1) ? box.max().x() : box.min().x(),
                                        (i & 2) ? box.max().y() : box.min().y(),
                                        (i & 4) ? box.max().z() : box.min().z());
            EXPECT_EQ(acc.getValue(corner), bg) << corner;
        }
        if (c.isZero()) {
            EXPECT_EQ(acc.getValue(openvdb::Coord(0)), -bg);
            EXPECT_FALSE(acc.isValueOn(openvdb::Coord(0)));
        }
        std::mt19937_64 rng(11);
        std::uniform_int_distribution<int> u(-64, 63);
        int inside = 0, outside = 0;
        for (int t = 0; t < 20000; ++t) {
            const openvdb::Coord ijk(u(rng), u(rng), u(rng));
            const JuliaSample s = sample(f, Vec3d(ijk.x() * h, ijk.y() * h, ijk.z() * h));
            const double sd = signedDistance(s, f.bailout);
            if (!s.escaped && sd < -h) {
                EXPECT_LT(acc.getValue(ijk), 0.0f) << ijk;
                ++inside;
            } else if (s.escaped && sd - f.epsilonFor(h) > 1.01 * bg) {
                EXPECT_EQ(acc.getValue(ijk), bg) << ijk;
                EXPECT_FALSE(acc.isValueOn(ijk));
                ++outside;
            }
        }
        EXPECT_GT(inside, 100);
        EXPECT_GT(outside, 1000);
    }
}

TEST(Volume, NoInteriorTileBesideAnOutsideVoxel)
{
    // A voxel at +band (clamped outside) and a face neighbour in an interior tile
    // (−band, no leaf) would be a jump of 2·band across one voxel: a false wall in
    // the renders, a hole in the mesh. The signed flood fill that once gave tiles
    // their sign produced exactly that on the classic set at 512^3 (a culled leaf
    // after a leaf ending inside, in z order: 26 boundary edges in its mesh); the
    // tiles now come from what the build knows (grid_assembly.cpp).
    FractalParams f;
    f.c = kClassic;
    f.epsilon = 0.003; // scenes/classic.toml
    const VolumeParams v = cube(512);
    const Volume vol = buildVolume(f, v);
    const float bg = float(v.band * v.voxelSize);
    const openvdb::FloatTree& tree = vol.surface->tree();
    auto acc = vol.surface->getConstAccessor();
    size_t checked = 0, bad = 0;
    for (auto leaf = tree.cbeginLeaf(); leaf; ++leaf) {
        const openvdb::Coord o = leaf->origin();
        for (auto it = leaf->cbeginValueAll(); it; ++it) {
            if (it.getValue() < bg) continue;
            const openvdb::Coord ijk = it.getCoord();
            const openvdb::Coord local = ijk - o;
            for (int axis = 0; axis < 3; ++axis)
                for (int side = -1; side <= 1; side += 2) {
                    if ((side < 0 && local[axis] != 0) || (side > 0 && local[axis] != 7)) continue;
                    openvdb::Coord n = ijk;
                    n[axis] += side;
                    if (acc.probeConstLeaf(n)) continue;
                    ++checked;
                    if (acc.getValue(n) < 0) {
                        if (bad < 5) ADD_FAILURE() << "voxel " << ijk << " at +band beside an interior tile at " << n;
                        ++bad;
                    }
                }
        }
    }
    std::printf("%zu outside voxels on leaf faces next to a tile, %zu beside an interior tile\n", checked, bad);
    EXPECT_GT(checked, 10000u);
    EXPECT_EQ(bad, 0u);
}

TEST(Volume, GridsNamesClassesAndTransform)
{
    FractalParams f;
    const VolumeParams v = cube(64);
    const Volume vol = buildVolume(f, v);
    EXPECT_EQ(vol.surface->getName(), "surface");
    EXPECT_EQ(vol.surface->getGridClass(), openvdb::GRID_LEVEL_SET);
    EXPECT_EQ(vol.density->getName(), "density");
    EXPECT_EQ(vol.density->getGridClass(), openvdb::GRID_FOG_VOLUME);
    EXPECT_EQ(vol.iterations->getName(), "iterations");
    EXPECT_FLOAT_EQ(vol.surface->background(), float(3 * v.voxelSize));
    // world = index · h, no offset.
    const openvdb::Vec3d w = vol.surface->indexToWorld(openvdb::Vec3d(10, -3, 7));
    EXPECT_NEAR(w.x(), 10 * v.voxelSize, 1e-15);
    EXPECT_NEAR(w.y(), -3 * v.voxelSize, 1e-15);
    EXPECT_NEAR(w.z(), 7 * v.voxelSize, 1e-15);
    EXPECT_TRUE(vol.surface->getCreator().rfind("hamilton ", 0) == 0);
    // Density: 0 outside, 1 deep inside, in [0, 1] on the band.
    float lo = 1, hi = 0;
    for (auto it = vol.density->cbeginValueOn(); it; ++it) {
        lo = nanMin(lo, *it);
        hi = nanMax(hi, *it);
    }
    EXPECT_GE(lo, 0.0f);
    EXPECT_LE(hi, 1.0f);
    EXPECT_EQ(vol.density->tree().getValue(openvdb::Coord(1000, 0, 0)), 0.0f);
    // Iterations: the smooth count n + 1 − log2(ln|z| / ln R), in [0, N + 1] on the band.
    for (auto it = vol.iterations->cbeginValueOn(); it; ++it) {
        ASSERT_GE(*it, 0.0f);
        ASSERT_LE(*it, float(f.maxIterations) + 1.0f);
    }
    EXPECT_EQ(vol.iterations->activeVoxelCount(), vol.surface->activeVoxelCount());
}

// Bounds that are not multiples of the block size, and not centred.
TEST(Volume, OffsetBoundsCulledEqualsDense)
{
    FractalParams f;
    f.c = kClassic;
    VolumeParams v;
    v.boundsMin = {-1.23, -0.71, -1.5};
    v.boundsMax = {1.41, 1.5, 0.37};
    v.voxelSize = 0.0217;
    BuildOptions dense;
    dense.dense = true;
    const Volume a = buildVolume(f, v), b = buildVolume(f, v, dense);
    EXPECT_EQ(a.indexBounds, indexBoundsFor(v));
    EXPECT_EQ(a.indexBounds.min(), openvdb::Coord(-56, -32, -69));
    EXPECT_EQ(a.indexBounds.max(), openvdb::Coord(64, 69, 17));
    expectSameActive(*a.surface, *b.surface, "surface");
    expectSameActive(*b.surface, *a.surface, "surface");
    // Nothing outside the index box is active.
    const openvdb::CoordBBox active = a.surface->evalActiveVoxelBoundingBox();
    EXPECT_TRUE(a.indexBounds.isInside(active));
}

namespace {

void expectValueError(const FractalParams& f, const VolumeParams& v, const std::string& message)
{
    try {
        buildVolume(f, v);
        ADD_FAILURE() << "no error; expected: " << message;
    } catch (const ValueError& e) {
        EXPECT_EQ(std::string(e.what()), message);
    }
}

} // namespace

TEST(Volume, BadParametersFailWithClearMessages)
{
    const FractalParams f;
    VolumeParams v;
    v.voxelSize = 0;
    expectValueError(f, v, "volume: voxel_size must be a positive number of world units, got 0");
    v.voxelSize = -0.5;
    expectValueError(f, v, "volume: voxel_size must be a positive number of world units, got -0.5");
    v.voxelSize = std::nan("");
    expectValueError(f, v, "volume: voxel_size must be a positive number of world units, got nan");
    v = VolumeParams();
    v.boundsMax.y = v.boundsMin.y;
    expectValueError(f, v,
                     "volume: bounds are empty: min [-1.5, -1.5, -1.5] is not below max [1.5, -1.5, 1.5] on "
                     "every axis");
    v = VolumeParams();
    v.band = 0;
    expectValueError(f, v, "volume: band must be at least 1 voxel, got 0");
    v = VolumeParams();
    FractalParams g;
    g.c.x = std::numeric_limits<double>::infinity();
    expectValueError(g, v, "fractal: c must be finite, got (-0.291, inf, 0.339, 0.437)");
    g = FractalParams();
    g.maxIterations = 0;
    expectValueError(g, v, "fractal: max_iterations must be at least 1, got 0");
    g = FractalParams();
    g.bailout = 1;
    expectValueError(g, v, "fractal: bailout must be a number above 1, got 1");
    v.boundsMin = {0.001, 0.001, 0.001};
    v.boundsMax = {0.002, 0.002, 0.002};
    expectValueError(FractalParams(), v, "volume: the bounds hold no voxel centre at voxel_size 0.00585938");
}

// The memory guard refuses before building, naming the estimate and the limit.
TEST(Volume, MemoryGuardRefusesBuildsAboveTheLimit)
{
    const FractalParams f;
    VolumeParams v = cube(512);
    v.memoryLimitGiB = 1.0 / 1024; // 1 MiB
    const size_t estimate = estimateVolumeBytes(f, v);
    char expected[256];
    std::snprintf(expected, sizeof(expected),
                  "volume: the build needs an estimated %.1f MiB, above the memory limit of 1.0 MiB "
                  "(volume.memory_limit; default half the physical memory)",
                  double(estimate) / double(1 << 20));
    try {
        buildVolume(f, v);
        ADD_FAILURE() << "no error";
    } catch (const ResourceError& e) {
        EXPECT_EQ(std::string(e.what()), expected);
    }
    // The default limit is half the physical memory.
    v.memoryLimitGiB = 0;
    EXPECT_GT(memoryLimitBytes(v), size_t(1) << 28);
}

// The estimate is conservative: above what the grids use, by less than 4x
// (measured 1.4x to 3.1x on these sets from 128³ to 512³).
TEST(Volume, MemoryEstimateBoundsTheGrids)
{
    for (const Quatd& c : {Quatd(0, 0, 0, 0), kClassic}) {
        FractalParams f;
        f.c = c;
        const VolumeParams v = cube(192);
        const Volume vol = buildVolume(f, v);
        const double ratio = double(vol.stats.estimatedBytes) / double(vol.stats.memoryBytes);
        EXPECT_GT(ratio, 1.0) << c;
        EXPECT_LT(ratio, 4.0) << c;
    }
}
