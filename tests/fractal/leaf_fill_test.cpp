// The leaf fill (leaf_evaluation.cpp) is one text over simd::Vec<float, 4> for float
// and double kernel results and for 4³ sub-blocks wholly in the box or cut by its
// faces. Checked here against the rule applied voxel by voxel to the batched kernel's
// own results (evaluateBatch on the voxel's sub-block, called by the test): a voxel of
// the box that was evaluated holds s = float(distance) − ε where |s| < band (active),
// −band at or below −band, +band above (inactive), and its iterations value is the
// kernel's, bitwise; a voxel of a culled sub-block holds +band and iterations 0; a
// voxel outside the box holds +band and 0 (ε is the build's, epsilonFor(h)). Bounds that cut sub-blocks on every face,
// the float kernel (max_iterations 10) and the double one (40: needsDouble).

#include "fractal/julia_batch.h"
#include "fractal/volume.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace hamilton;
using namespace hamilton::fractal;

namespace {

template <typename T>
void expectFillRule(const FractalParams& f, const VolumeParams& v)
{
    const Volume vol = buildVolume(f, v);
    ASSERT_TRUE(vol.iterations);
    const KernelParams<T> kernel = KernelParams<T>::make(f);
    const float band = float(v.band * v.voxelSize), eps = float(f.epsilonFor(v.voxelSize));
    const double h = v.voxelSize;
    const openvdb::CoordBBox box = vol.indexBounds;
    size_t active = 0, below = 0, above = 0, culled = 0, outsideBox = 0, cutSubBlocks = 0;
    for (auto it = vol.surface->tree().cbeginLeaf(); it; ++it) {
        const auto* iter = vol.iterations->tree().probeConstLeaf(it->origin());
        ASSERT_NE(iter, nullptr);
        for (int sub = 0; sub < 8; ++sub) {
            const openvdb::Coord o = it->origin().offsetBy(4 * (sub >> 2), 4 * ((sub >> 1) & 1), 4 * (sub & 1));
            const openvdb::CoordBBox subBox(o, o.offsetBy(3));
            const bool cut = box.hasOverlap(subBox) && !box.isInside(subBox);
            BatchPoints<T> in;
            for (int a = 0, l = 0; a < 4; ++a)
                for (int b = 0; b < 4; ++b)
                    for (int c = 0; c < 4; ++c, ++l) {
                        in.x[l] = T(double(o.x() + a) * h);
                        in.y[l] = T(double(o.y() + b) * h);
                        in.z[l] = T(double(o.z() + c) * h);
                    }
            BatchResult<T> res;
            evaluateBatch(kernel, in, res);
            bool evaluated = false;
            for (int a = 0, l = 0; a < 4; ++a)
                for (int b = 0; b < 4; ++b)
                    for (int c = 0; c < 4; ++c, ++l) {
                        const openvdb::Coord ijk = o.offsetBy(a, b, c);
                        const openvdb::Index n = it->coordToOffset(ijk);
                        const float value = it->getValue(n), mu = iter->getValue(n);
                        if (!box.isInside(ijk)) {
                            ASSERT_FALSE(it->isValueOn(n)) << ijk;
                            ASSERT_EQ(value, band) << ijk;
                            ASSERT_EQ(mu, 0.0f) << ijk;
                            ++outsideBox;
                            continue;
                        }
                        if (mu == 0.0f) { // culled (the kernel's count is ≥ 1 wherever it ran)
                            ASSERT_FALSE(it->isValueOn(n)) << ijk;
                            ASSERT_EQ(value, band) << ijk;
                            ++culled;
                            continue;
                        }
                        evaluated = true;
                        ASSERT_EQ(mu, float(res.smoothIterations[l])) << ijk;
                        const float s = float(res.distance[l]) - eps;
                        if (s < band && s > -band) {
                            ASSERT_TRUE(it->isValueOn(n)) << ijk;
                            ASSERT_EQ(value, s) << ijk;
                            ++active;
                        } else {
                            ASSERT_FALSE(it->isValueOn(n)) << ijk << " s " << s;
                            ASSERT_EQ(value, s <= -band ? -band : band) << ijk << " s " << s;
                            (s <= -band ? below : above) += 1;
                        }
                    }
            cutSubBlocks += cut && evaluated;
        }
    }
    // Every branch of the fill was met, cut sub-blocks among the evaluated ones. (A
    // culled sub-block inside a kept leaf did not occur at this resolution, nor at
    // h = 0.0117: `culled` stays 0, so that branch is checked only if it occurs.)
    EXPECT_GT(active, 1000u);
    EXPECT_GT(below, 100u);
    EXPECT_GT(above, 1000u);
    EXPECT_GT(outsideBox, 100u);
    EXPECT_GT(cutSubBlocks, 20u);
    (void)culled;
}

VolumeParams offsetBounds()
{
    VolumeParams v; // bounds whose faces cut 4³ sub-blocks on every axis
    v.boundsMin = {-1.23, -0.71, -1.5};
    v.boundsMax = {1.41, 1.5, 0.37};
    v.voxelSize = 0.0217;
    return v;
}

} // namespace

TEST(LeafFill, FloatKernelValuesFollowTheRuleVoxelByVoxel)
{
    openvdb::initialize();
    FractalParams f;
    f.c = Quatd(-0.291, -0.399, 0.339, 0.437);
    ASSERT_FALSE(needsDouble(f));
    expectFillRule<float>(f, offsetBounds());
}

TEST(LeafFill, DoubleKernelValuesFollowTheRuleVoxelByVoxel)
{
    openvdb::initialize();
    FractalParams f;
    f.c = Quatd(-0.291, -0.399, 0.339, 0.437);
    f.maxIterations = 40;
    ASSERT_TRUE(needsDouble(f));
    expectFillRule<double>(f, offsetBounds());
}
