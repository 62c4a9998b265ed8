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

#include <openvdb/openvdb.h>

#include <algorithm>
#include <cmath>

namespace hamilton::render {

namespace march {
constexpr float kSafety = 0.9f;     ///< κ: fraction of s stepped
constexpr float kMinStep = 0.5f;    ///< voxels
constexpr float kBracket = 0.01f;   ///< voxels: root bracket width to stop at
constexpr float kResidual = 0.005f; ///< voxels: |s| to stop at
constexpr int kMaxRootSteps = 24;

/// Illinois false position on [a, b] with f(a) = fa > 0 ≥ fb = f(b); halving the
/// retained end's value when the same end is kept twice makes it superlinear.
template <typename SampleFn>
inline float findRoot(const SampleFn& f, float a, float fa, float b, float fb, float voxelSize)
{
    const float bracket = kBracket * voxelSize;
    const float residual = kResidual * voxelSize;
    int side = 0;
    for (int i = 0; i < kMaxRootSteps && b - a > bracket; ++i) {
        float m = b - fb * (b - a) / (fb - fa);
        if (!(m > a && m < b)) m = 0.5f * (a + b);
        const float fm = f(m);
        if (std::fabs(fm) < residual) return m;
        if (fm <= 0.0f) {
            b = m;
            fb = fm;
            if (side == -1) fa *= 0.5f;
            side = -1;
        } else {
            a = m;
            fa = fm;
            if (side == 1) fb *= 0.5f;
            side = 1;
        }
    }
    return fa - fb > 0.0f ? b - fb * (b - a) / (fb - fa) : b;
}

/// No empty-space skipping (see sphereTrace).
struct NoSkip {
    float operator()(float) const { return 0.0f; }
};

/// The sphere trace of the file comment over [t0, t1] of s(t) = f(t) (world units).
/// `steps` counts samples. With `anyHit` (shadow and AO rays) the first sign change
/// ends the trace unrefined: *tHit is then only the end of the bracketing step.
/// `skip(t)` is a step (world units) known to cross no point with s ≤ 0 from t (e.g.
/// from cells whose corners are all positive); the trace steps at least that far.
template <typename SampleFn, typename SkipFn = NoSkip>
inline bool sphereTrace(const SampleFn& f, float t0, float t1, float voxelSize, float* tHit,
                        unsigned* steps, bool anyHit = false, const SkipFn& skip = NoSkip{})
{
    float t = t0;
    float s = f(t);
    unsigned n = 1;
    bool hit = false;
    if (s <= 0.0f) {
        *tHit = t;
        hit = true;
    } else {
        const float minStep = kMinStep * voxelSize;
        while (t < t1) {
            const float tn = std::min(t + std::max(std::max(kSafety * s, minStep), skip(t)), t1);
            const float sn = f(tn);
            ++n;
            if (sn <= 0.0f) {
                *tHit = anyHit ? tn : findRoot(f, t, s, tn, sn, voxelSize);
                hit = true;
                break;
            }
            t = tn;
            s = sn;
        }
    }
    *steps += n;
    return hit;
}
} // namespace march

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

    /// Trilinear blend of a cell's corners c[4x + 2y + z] at weights (u, v, w), z
    /// first, then y, then x: the one order every sampler here uses (the batched one
    /// in brick_march.h too), so that they all round alike.
    __attribute__((always_inline)) static float lerpCorners(const float c[8], float u, float v, float w)
    {
        const float c00 = c[0] + w * (c[1] - c[0]);
        const float c01 = c[2] + w * (c[3] - c[2]);
        const float c10 = c[4] + w * (c[5] - c[4]);
        const float c11 = c[6] + w * (c[7] - c[6]);
        const float c0 = c00 + v * (c01 - c00);
        const float c1 = c10 + v * (c11 - c10);
        return c0 + u * (c1 - c0);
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
