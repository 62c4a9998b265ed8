#pragma once
/// \file marcher.h
/// Sphere tracing on trilinear samples of the `surface` level set (internal to
/// src/render: it includes OpenVDB, so only .cpp files include it).
///
/// The level set stores s(p) = d(p) − ε in world units at voxel centres (integer
/// index coordinates). Between them s is trilinear. Along a ray the marcher steps
///     t ← t + max(κ·s(t), ½ voxel),   κ = 0.9,
/// which never crosses the zero set while s is a distance bound (κ < 1 leaves room
/// for the trilinear field and the distance estimate being approximate); a sign change
/// brackets a root, refined by Illinois false position (Dowell & Jarratt 1971) until
/// the bracket is narrower than 1/100 voxel or |s| < 1/200 voxel. The ½-voxel floor
/// bounds the steps through a box (its size in voxels × 2 at most); it can step over
/// slivers thinner than half a voxel, which the volume does not resolve anyway.
/// Inside a brick the step is also at least the distance that the brick's skip masks
/// prove free of cells with a corner ≤ 0 (brick.h), an exact bound.

#include "core/vec3.h"
#include "render/march.h"

#include <openvdb/openvdb.h>

#include <algorithm>
#include <cmath>

namespace hamilton::render {


class Marcher {
public:
    using GridType = openvdb::FloatGrid;
    using TreeType = GridType::TreeType;
    using LeafType = TreeType::LeafNodeType;
    using Accessor = openvdb::tree::ValueAccessor<const TreeType>;

    /// `surface` must have a uniform linear transform (voxel size, any translation).
    /// Throws ValueError otherwise. Keeps a reference: the grid must outlive the marcher.
    explicit Marcher(const GridType& surface);

    /// A new accessor of the surface tree (one per thread).
    Accessor accessor() const { return Accessor(mGrid->tree()); }

    float voxelSize() const { return mVoxelSize; } ///< world units
    float invVoxelSize() const { return mInvVoxel; } ///< 1 / voxelSize(), as indexFromWorld uses it
    Vec3f worldOrigin() const { return mOrigin; }    ///< world position of index (0, 0, 0)

    /// Index-space position of a world point.
    Vec3f indexFromWorld(const Vec3f& p) const
    {
        return Vec3f((p.x - mOrigin.x) * mInvVoxel, (p.y - mOrigin.y) * mInvVoxel,
                     (p.z - mOrigin.z) * mInvVoxel);
    }

    /// s at an index-space point (world units), trilinear between voxel centres.
    float sample(Accessor& acc, const Vec3f& index) const
    {
        return trilinearOf(acc, index.x, index.y, index.z);
    }

    /// Trilinear interpolation of the tree behind `acc` (any float tree, e.g. the
    /// iterations grid with the same transform).
    template <typename AccessorT>
    static float trilinearOf(AccessorT& acc, float x, float y, float z);

    /// The eight corners of the cell whose first corner is at `p` in an array with
    /// strides `sx` (x), `sy` (y) and 1 (z), in lerpCorners' order: c[4x + 2y + z].
    __attribute__((always_inline)) static void gatherCorners(const float* p, int sx, int sy, float c[8])
    {
        c[0] = p[0];
        c[1] = p[1];
        c[2] = p[sy];
        c[3] = p[sy + 1];
        c[4] = p[sx];
        c[5] = p[sx + 1];
        c[6] = p[sx + sy];
        c[7] = p[sx + sy + 1];
    }

    /// Trilinear blend of a cell's corners c[4x + 2y + z] at weights (u, v, w):
    /// march::trilinear, the one order every sampler uses (the brick march too).
    __attribute__((always_inline)) static float lerpCorners(const float c[8], float u, float v, float w)
    {
        return march::trilinear(c, u, v, w);
    }

private:
    const GridType* mGrid;
    Vec3f mOrigin;          ///< world position of index (0, 0, 0)
    float mVoxelSize = 1;   ///< world units
    float mInvVoxel = 1;
};

template <typename AccessorT>
inline float Marcher::trilinearOf(AccessorT& acc, float x, float y, float z)
{
    using LeafT = typename AccessorT::LeafNodeT;
    const float fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
    const float u = x - fx, v = y - fy, w = z - fz;
    const int ix = int(fx), iy = int(fy), iz = int(fz);
    const openvdb::Coord ijk(ix, iy, iz);
    float c[8];
    constexpr int kMask = int(LeafT::DIM) - 1;
    if ((ix & kMask) != kMask && (iy & kMask) != kMask && (iz & kMask) != kMask) {
        // All eight corners in one leaf (or one tile): read the leaf buffer directly.
        const LeafT* leaf = acc.probeConstLeaf(ijk);
        if (!leaf) return acc.getValue(ijk); // a tile: constant over the cell
        const float* data = leaf->buffer().data();
        const int o = ((ix & kMask) << (2 * LeafT::LOG2DIM)) | ((iy & kMask) << LeafT::LOG2DIM) |
                      (iz & kMask);
        gatherCorners(data + o, 1 << (2 * LeafT::LOG2DIM), 1 << LeafT::LOG2DIM, c);
    } else {
        c[0] = acc.getValue(ijk);
        c[1] = acc.getValue(ijk.offsetBy(0, 0, 1));
        c[2] = acc.getValue(ijk.offsetBy(0, 1, 0));
        c[3] = acc.getValue(ijk.offsetBy(0, 1, 1));
        c[4] = acc.getValue(ijk.offsetBy(1, 0, 0));
        c[5] = acc.getValue(ijk.offsetBy(1, 0, 1));
        c[6] = acc.getValue(ijk.offsetBy(1, 1, 0));
        c[7] = acc.getValue(ijk.offsetBy(1, 1, 1));
    }
    return lerpCorners(c, u, v, w);
}

} // namespace hamilton::render
