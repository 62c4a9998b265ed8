// The volume builder: culled equals dense, thread-count invariance, the c = 0 ball's
// zero crossing, signs, bad parameters, the memory guard.

#include "fractal/volume.h"

#include "core/error.h"
#include "fractal/julia.h"
#include "fractal/parallel.h"

#include <gtest/gtest.h>
#include <openvdb/tools/Interpolation.h>

#include <cmath>
#include <string>

using namespace hamilton;
using namespace hamilton::fractal;

namespace {

const Quatd kClassic(-0.291, -0.399, 0.339, 0.437);

VolumeParams cube(int voxels, double half = 1.5)
{
    VolumeParams v;
    v.boundsMin = {-half, -half, -half};
    v.boundsMax = {half, half, half};
    v.voxelSize = 2 * half / voxels;
    return v;
}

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
};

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
    const VolumeParams v = cube(128);
    BuildOptions dense;
    dense.dense = true;
    const Volume a = buildVolume(f, v);
    const Volume b = buildVolume(f, v, dense);
    const size_t n = expectSameActive(*a.surface, *b.surface, "surface");
    expectSameActive(*b.surface, *a.surface, "surface (dense in culled)");
    expectSameActive(*a.iterations, *b.iterations, "iterations");
    EXPECT_GT(n, 10000u) << "the set should have a surface in the box";
    // Culling did work: far fewer evaluations than voxels.
    EXPECT_EQ(b.stats.voxelEvaluations, size_t(128) * 128 * 128);
    EXPECT_LT(a.stats.voxelEvaluations, b.stats.voxelEvaluations / 2);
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
                               Quatd(std::cos(0.4), 0, std::sin(0.4), 0)}),
    [](const ::testing::TestParamInfo<CullCase>& i) { return std::string(i.param.name); });
