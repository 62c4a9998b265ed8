// Evaluating one leaf of the volume (leaf_evaluation.h): pass 3 of the builder.
//
// Inside an evaluated leaf, each 4³ sub-block (one kernel batch of 64 voxels) is
// tested with the culling bound (culling.cpp; the eight in one batch) and skipped
// when outside. Leaves are filled directly (no accessor per voxel): the values are
// written to a scratch leaf on the stack and copied once into a leaf node, which is
// allocated only when a voxel is active. The leaf also reports the neighbours into
// which the region above −band can continue, for the surface following.
//
// `iterations` (and `orbit_trap`, when asked for) hold the kernel's value on every
// voxel the kernel evaluated, active or not: the renderer interpolates them
// trilinearly at a hit, and a corner of the hit's cell can lie just outside the
// band (where the estimate jumps at ∂K_N) or in the clamped interior. With the
// background there instead, the gather mixed 0 into the hit's value (issue 15).

#include "fractal/leaf_evaluation.h"

#include "fractal/culling.h"
#include "fractal/julia_batch.h"
#include "util/error.h"
#include "util/lanes.h"

#include <cmath>
#include <cstring>
#include <string>

namespace hamilton::fractal::detail {

namespace {

/// The values of one leaf while it is evaluated, on the stack: the leaf nodes are
/// allocated only for leaves with an active voxel, filled by one copy (no fill
/// value written first, no allocation and free for the many leaves that end empty).
struct LeafScratch {
    alignas(64) float values[LeafT::SIZE];     ///< surface values (background +band)
    alignas(64) float iterations[LeafT::SIZE]; ///< smooth escape count (background 0)
    alignas(64) float orbitTrap[LeafT::SIZE];  ///< orbit trap distance (background 0; ctx.buildOrbitTrap)
    LeafT::NodeMaskType active;                ///< active voxels (|s| < band)
};

/// The kernel's results for the 4³ voxels at `origin`, lane a·16 + b·4 + c for voxel
/// origin + (a, b, c).
template <typename T>
void evaluateSubBlockPoints(const BuildContext& ctx, const KernelParams<T>& kernel, const openvdb::Coord& origin,
                            BatchResult<T>& res, TaskStats& stats)
{
    BatchPoints<T> in;
    for (int a = 0, l = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b)
            for (int c = 0; c < 4; ++c, ++l) {
                in.x[l] = T(double(origin.x() + a) * ctx.h);
                in.y[l] = T(double(origin.y() + b) * ctx.h);
                in.z[l] = T(double(origin.z() + c) * ctx.h);
            }
    evaluateBatch(kernel, in, res);
    stats.voxelEvaluations += kBatchSize;
}

/// Which voxels of the 4³ sub-block at `origin` lie in the index box, axis by axis:
/// voxel origin + (a, b, c) does when x[a] and y[b] and bit c of z.
struct SubBlockInBox {
    bool x[4], y[4];
    unsigned z = 0;
    SubBlockInBox(const openvdb::CoordBBox& box, const openvdb::Coord& origin)
    {
        const openvdb::Coord lo = box.min(), hi = box.max();
        for (int i = 0; i < 4; ++i) {
            x[i] = lo.x() <= origin.x() + i && origin.x() + i <= hi.x();
            y[i] = lo.y() <= origin.y() + i && origin.y() + i <= hi.y();
            if (lo.z() <= origin.z() + i && origin.z() + i <= hi.z()) z |= 1u << i;
        }
    }
};

/// Evaluates the 4³ voxels at `origin` (inside the leaf of `leaf`) and stores all 64
/// of them, one z row of four lanes at a time (simd::Vec<float, 4>): a voxel in the
/// box gets its value (s = distance − ε; −band at or below −band, the background
/// +band from +band up and for NaN, s itself between, where the voxel is active),
/// its iterations and trap; a voxel outside the box gets what a fresh leaf holds
/// (+band, 0, 0). The voxels of the box above −band are marked in `notInside`. One
/// text for float and double results and for sub-blocks wholly in the box or cut by
/// its faces (their lanes outside the box masked off).
template <typename T>
void evaluateSubBlock(const BuildContext& ctx, const KernelParams<T>& kernel, const openvdb::Coord& origin,
                      LeafScratch& leaf, LeafT::NodeMaskType& notInside, TaskStats& stats)
{
    using F = simd::Vec<float, 4>;
    using M = F::MaskType;
    BatchResult<T> res;
    evaluateSubBlockPoints(ctx, kernel, origin, res, stats);
    const F bg(ctx.bandF), negBg(-ctx.bandF), eps(ctx.epsilonF), zero(0.0f);
    const int x0 = origin.x() & 7, y0 = origin.y() & 7, z0 = origin.z() & 7;
    const SubBlockInBox inBox(ctx.box, origin); // the lanes of a row: z
    const M rowIn = M::fromBits(inBox.z), none = M::all(false);
    for (int a = 0, l = 0; a < 4; ++a) {
        uint64_t active = 0, above = 0; // bit 8 y + z of word x0 + a
        for (int b = 0; b < 4; ++b, l += 4) {
            const int base = ((x0 + a) << 6) | ((y0 + b) << 3) | z0;
            const M in = inBox.x[a] && inBox.y[b] ? rowIn : none;
            // Ordered compares: NaN is neither active nor below.
            const F s = F::loadConverted(&res.distance[l]) - eps;
            const M isActive = in & (s < bg) & (s > negBg);
            const M below = in & (s <= negBg);
            simd::select(below, negBg, simd::select(isActive, s, bg)).store(&leaf.values[base]);
            simd::select(in, F::loadConverted(&res.smoothIterations[l]), zero).store(&leaf.iterations[base]);
            if (ctx.buildOrbitTrap)
                simd::select(in, F::loadConverted(&res.orbitTrap[l]), zero).store(&leaf.orbitTrap[base]);
            const int bit = ((y0 + b) << 3) | z0;
            active |= uint64_t(simd::bits(isActive)) << bit;
            above |= uint64_t(simd::bits(simd::andNot(in, below))) << bit;
        }
        leaf.active.template getWord<uint64_t>(x0 + a) |= active;
        notInside.template getWord<uint64_t>(x0 + a) |= above;
    }
}

/// Sets the 4³ sub-block at `origin` of the scratch leaf to the background (+band,
/// iterations 0), as a fresh leaf holds it.
void fillSubBlock(const BuildContext& ctx, const openvdb::Coord& origin, LeafScratch& leaf)
{
    const int x0 = origin.x() & 7, y0 = origin.y() & 7, z0 = origin.z() & 7;
    for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) {
            const int base = ((x0 + a) << 6) | ((y0 + b) << 3) | z0;
            for (int c = 0; c < 4; ++c) {
                leaf.values[base + c] = ctx.bandF;
                leaf.iterations[base + c] = 0.0f;
                leaf.orbitTrap[base + c] = 0.0f;
            }
        }
}

/// Which of the eight 4³ sub-blocks of the leaf at `origin` overlap the index box
/// (`inBox`) and which of those the culling bound proves outside (`outside`), in one
/// batch (lane n: sub-block origin + 4 (n >> 2, (n >> 1) & 1, n & 1)).
void boundSubBlocks(const BuildContext& ctx, const openvdb::Coord& origin, bool inBox[kBoundBatch],
                    bool outside[kBoundBatch], TaskStats& stats)
{
    BoundPoints centres;
    for (int n = 0; n < kBoundBatch; ++n) {
        const openvdb::Coord o = origin.offsetBy(4 * (n >> 2), 4 * ((n >> 1) & 1), 4 * (n & 1));
        inBox[n] = ctx.box.hasOverlap(openvdb::CoordBBox(o, o.offsetBy(3)));
        outside[n] = false;
        centres.x[n] = (o.x() + 1.5) * ctx.h;
        centres.y[n] = (o.y() + 1.5) * ctx.h;
        centres.z[n] = (o.z() + 1.5) * ctx.h;
    }
    if (ctx.dense) return;
    const double halfDiagonal = std::sqrt(3.0) * 1.5 * ctx.h;
    BoundResult bound;
    evaluateBounds(ctx.kernelD, centres, halfDiagonal, bound);
    for (int n = 0; n < kBoundBatch; ++n) {
        if (!inBox[n]) continue;
        ++stats.blockEvaluations;
        outside[n] = boundIsOutside(ctx, bound.value[n], bound.toKN[n], halfDiagonal);
        if (outside[n]) ++stats.culledOutside;
    }
}

/// The neighbours (faces, edges, corners) into which the region above −band,
/// 26-connected, can continue: those whose shared boundary holds such a voxel.
/// Bit 9(dx+1) + 3(dy+1) + (dz+1) as LeafResult::neighbours.
uint32_t neighboursAbove(const LeafT::NodeMaskType& notInside)
{
    // Word w of the mask holds x = w; bit 8 y + z within it.
    uint64_t words[8];
    for (int w = 0; w < 8; ++w) words[w] = notInside.getWord<uint64_t>(w);
    const uint64_t yMask[3] = {0xffull, ~0ull, 0xffull << 56};
    const uint64_t zMask[3] = {0x0101010101010101ull, ~0ull, 0x8080808080808080ull};
    uint32_t neighbours = 0;
    for (int d = 0; d < 27; ++d) {
        if (d == 13) continue; // the leaf itself
        const int dx = d / 9, dy = (d / 3) % 3, dz = d % 3; // 0, 1, 2 for −1, 0, +1
        const uint64_t m = yMask[dy] & zMask[dz];
        const int x0 = dx == 2 ? 7 : 0, x1 = dx == 0 ? 0 : 7;
        bool any = false;
        for (int x = x0; x <= x1 && !any; ++x) any = (words[x] & m) != 0;
        if (any) neighbours |= uint32_t(1) << d;
    }
    return neighbours;
}

/// The surface crossings of a leaf (SurfaceSamples): per axis and mask word, the
/// voxels i whose neighbour j = i + step along that axis is in the leaf, both active,
/// and of the other sign (s < 0 against s ≥ 0). Word w holds x = w, bit 8 y + z.
struct Crossings {
    uint64_t x[8], y[8], z[8];
};

Crossings crossingsOf(const float* values, const LeafT::NodeMaskType& active)
{
    uint64_t on[8], neg[8];
    for (int w = 0; w < 8; ++w) {
        on[w] = active.getWord<uint64_t>(w);
        uint64_t n = 0;
        for (int b = 0; b < 64; b += 4) // s < 0, four at a time
            n |= uint64_t(simd::bits(simd::Vec<float, 4>::load(values + 64 * w + b) < simd::Vec<float, 4>(0.0f))) << b;
        neg[w] = n;
    }
    Crossings c;
    constexpr uint64_t kZBelow7 = 0x7f7f7f7f7f7f7f7full; // z < 7
    constexpr uint64_t kYBelow7 = 0x00ffffffffffffffull; // y < 7
    for (int w = 0; w < 8; ++w) {
        c.z[w] = on[w] & (on[w] >> 1) & (neg[w] ^ (neg[w] >> 1)) & kZBelow7;
        c.y[w] = on[w] & (on[w] >> 8) & (neg[w] ^ (neg[w] >> 8)) & kYBelow7;
        c.x[w] = w < 7 ? on[w] & on[w + 1] & (neg[w] ^ neg[w + 1]) : 0;
    }
    return c;
}

/// Appends `v` interpolated to every crossing of `c` (SurfaceSamples).
void appendCrossings(const float* s, const float* v, const Crossings& c, std::vector<float>& out)
{
    const auto along = [&](const uint64_t* words, int step) {
        for (int w = 0; w < 8; ++w)
            for (uint64_t bits = words[w]; bits; bits &= bits - 1) {
                const int i = 64 * w + __builtin_ctzll(bits), j = i + step;
                const float t = s[i] / (s[i] - s[j]);
                const float value = v[i] + t * (v[j] - v[i]);
                if (std::isfinite(value)) out.push_back(value);
            }
    };
    along(c.x, 64);
    along(c.y, 8);
    along(c.z, 1);
}

/// A leaf node at `origin` holding `values` (LeafT::SIZE of them) with the scratch
/// leaf's active mask.
std::unique_ptr<LeafT> makeLeaf(const openvdb::Coord& origin, const float* values, float background,
                                const LeafT::NodeMaskType& active)
{
    std::unique_ptr<LeafT> node(new LeafT(openvdb::PartialCreate(), origin, background, false));
    node->buffer().allocate(); // uninitialised: every value is copied below
    std::memcpy(node->buffer().data(), values, sizeof(float) * LeafT::SIZE);
    node->setValueMask(active);
    return node;
}

} // namespace

std::vector<float> gatherSamples(tbb::enumerable_thread_specific<std::vector<float>>& perThread)
{
    size_t n = 0;
    for (const std::vector<float>& v : perThread) n += v.size();
    std::vector<float> all;
    all.reserve(n);
    for (const std::vector<float>& v : perThread) all.insert(all.end(), v.begin(), v.end());
    return all;
}

LeafResult evaluateLeaf(const BuildContext& ctx, const openvdb::Coord& origin)
{
    LeafResult r;
    thread_local LeafScratch leaf;
    leaf.active.setOff(); // the values: every sub-block below is written or filled
    LeafT::NodeMaskType notInside; // voxels of the box above −band
    bool inBox[kBoundBatch], outside[kBoundBatch];
    boundSubBlocks(ctx, origin, inBox, outside, r.stats);
    for (int a = 0; a < 8; a += 4)
        for (int b = 0; b < 8; b += 4)
            for (int c = 0; c < 8; c += 4) {
                const openvdb::Coord o = origin.offsetBy(a, b, c);
                const int n = (a / 4) * 4 + (b / 4) * 2 + c / 4;
                if (inBox[n] && !outside[n]) {
                    if (ctx.useDouble)
                        evaluateSubBlock(ctx, ctx.kernelD, o, leaf, notInside, r.stats);
                    else
                        evaluateSubBlock(ctx, ctx.kernelF, o, leaf, notInside, r.stats);
                    continue;
                }
                fillSubBlock(ctx, o, leaf);
                if (!inBox[n]) continue;
                // Culled: outside, its voxels in the box above −band (a z row at a time).
                const SubBlockInBox in(ctx.box, o);
                for (int i = 0; i < 4; ++i)
                    for (int j = 0; j < 4; ++j)
                        if (in.x[i] && in.y[j])
                            notInside.getWord<uint64_t>((o.x() & 7) + i) |=
                                uint64_t(in.z) << ((((o.y() & 7) + j) << 3) | (o.z() & 7));
            }
    r.neighbours = neighboursAbove(notInside);
    r.origin = origin;
    if (leaf.active.isOff()) { // no active voxel
        const openvdb::CoordBBox leafBox(origin, origin.offsetBy(7));
        if (ctx.box.isInside(leafBox)) {
            r.wholeInside = notInside.isOff();
            return r;
        }
        // A leaf the box's face cuts: when the set fills its part of the box (voxels at
        // or below −band there), it is kept as a leaf, inside in the box and outside
        // beyond it, so that the surface closes half a voxel past the face (the mesh's
        // cap, the renderer's). Dropped, it left the background there, and a hole in
        // the cap wherever the set reached the box's upper faces deep inside.
        openvdb::CoordBBox part = leafBox; // the leaf's voxels in the box
        part.intersect(ctx.box);
        if (part.empty() || notInside.countOn() >= part.volume()) return r;
    }
    if (ctx.leafCount->fetch_add(1) + 1 > ctx.leafLimit)
        throw ResourceError("volume: the build exceeded its memory budget of " +
                            std::to_string(ctx.leafLimit) +
                            " leaf nodes (the limit is set by volume.memory_limit); "
                            "use a coarser voxel size or smaller bounds");
    if (ctx.samples && (ctx.buildIterations || ctx.buildOrbitTrap)) {
        const Crossings crossings = crossingsOf(leaf.values, leaf.active);
        if (ctx.buildIterations)
            appendCrossings(leaf.values, leaf.iterations, crossings, ctx.samples->iterations.local());
        if (ctx.buildOrbitTrap)
            appendCrossings(leaf.values, leaf.orbitTrap, crossings, ctx.samples->orbitTrap.local());
    }
    r.surface = makeLeaf(origin, leaf.values, ctx.bandF, leaf.active);
    if (ctx.buildIterations) r.iterations = makeLeaf(origin, leaf.iterations, 0.0f, leaf.active);
    if (ctx.buildOrbitTrap) r.orbitTrap = makeLeaf(origin, leaf.orbitTrap, 0.0f, leaf.active);
    return r;
}

} // namespace hamilton::fractal::detail
