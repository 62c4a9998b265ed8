// The tiled, TBB-parallel volume builder (see volume.h).
//
// The build has three passes over the lattice of 8³ leaves covering the index box.
//  1. Outside culling, TBB-parallel over 32³ blocks: each block is walked as an
//     octree 32³ → 16³ → 8³, and a block the bound below proves outside the band is
//     dropped. The leaves that survive are the candidates.
//  2. Surface following from the outside: the candidates that touch (by a face) a
//     culled leaf or the edge of the lattice are the seeds; a wave of leaves is
//     evaluated in parallel, and every evaluated leaf adds to the next wave those of
//     its 26 neighbours (among the candidates) whose shared face, edge or corner
//     holds a voxel above −band: the region above −band, 26-connected, can only
//     continue there. Candidates that no wave reaches lie behind a closed layer of wholly
//     inside leaves and are never evaluated; the signed flood fill makes them
//     interior. (A band component enclosed by interior on every side, a pocket of
//     escaping points inside the set that reaches infinity only through the fourth
//     dimension, would be missed; the culled == dense tests found none.)
//  3. Inside an evaluated leaf, each 4³ sub-block (one kernel batch of 64 voxels)
//     is tested with the same bound and skipped when outside.
// Leaves are filled directly (no accessor per voxel) and inserted into one tree in
// the order of the waves, which depends only on the parameters, so the grid is
// identical for any number of threads.
//
// The culling bound. Let v(p) be the stored signed value before ε (volume.h: the
// distance estimate d outside, the linearised interior distance inside) and
// s = v − ε. A voxel is active when |s| < b, b = band · h. For a block with centre
// p and half-diagonal r (world units, over voxel centres), if d were L-Lipschitz,
// every voxel q of the block would satisfy d(q) ≥ d(p) − L r, so
//     d(p) − ε ≥ b + L r   ⇒  the whole block is outside the band (s ≥ b).
// d is not Lipschitz with a known constant: the distance estimate is only an
// estimate (Hart et al. 1989 bound it for complex polynomials via Koebe's 1/4
// theorem; for quaternions there is no proof), it jumps slightly across escape-count
// boundaries (|z| at escape lies in (R, R² + |c|]), and it overshoots badly where
// the orbit of p passes close to 0, because |z'_N| = ∏ k |z_n|^(k−1) then is small at
// p but not at its neighbours (z³: by a factor of 10 within two voxels). Two guards:
//  - the orbit penalty: over the ball of radius r, |z_n(q)| ≤ |z_n(p)| + |z'_n(p)| r
//    to first order, so |z'_N| can grow by at most ∏_n (1 + r |z'_n| / |z_n|)^(k−1);
//    the test uses d(p) divided by that product (blockValue);
//  - the safety factor L = kLipschitzSafety = 2, twice the slope of a true
//    distance; a non-finite value (an orbit through 0) gives no information;
//  - d estimates the distance to the set K, not to K_N (points that survive N
//    steps but would escape later, stored as inside): the block must also be
//    farther than L_K r from K_N, for which we use the linearised distance to
//    {q : |z_n(q)| ≤ R} at the escape step n, |z_n| ln(|z_n| / R) / |z'_n|, with
//    the same penalty (without it, 0.02% of the active voxels at 1024³ were lost).
//    L_K = kKnSafety = 1: at 1024³ L_K = 1 and 2 give the same grid, 0.5 loses
//    17 voxels.
// With the penalty, the culled == dense tests pass down to L = 1 (and fail for z³
// at L = 0.5, all sets at L = 0.25), so L = 2 leaves a margin of 2 to 4.
// The bound is validated, not proved: tests/fractal/volume_test.cpp builds several
// sets (c = 0, the classic set, z³, rotated slices) at 128³ with and without culling
// and requires the same active voxels and values; distance_test.cpp measures the
// ratio d / (true distance). Inside, the interior distance is no bound at all (it
// falls to −∞ wherever an orbit passes near 0, right beside the surface), which is
// why interior blocks are found by surface following and not by a test at a point.
//
// Escape mode (fractal.surface = "escape"): v is the linearised distance to ∂K_N
// after exactly N steps (julia.h, iterateEscape), ε = 0, and the same test applies
// to v itself (v/P ≥ b + L r and v/P ≥ L_K r); escape_test.cpp checks culled ==
// dense at 128³.
//
// The memory guard. Before building, a probe evaluates v on a 32-per-axis lattice
// of spacing H over the bounds; the samples with |v − ε| < H/2 lie in a shell of
// thickness ≈ H around the surface, so the area is A ≈ count · H². A surface of
// area A in leaves of side a = 8h touches about A (t + 1.5 a) / a³ leaves (t: band
// thickness; 1.5 a: mean width of a cube); each leaf costs about 2.1 KB per grid,
// for three grids plus the fog conversion's copy, plus internal nodes. A fractal's
// area grows as h shrinks (finer ε), so the estimate is multiplied by
// kAreaSafety = 1.5. While building, the number of leaves is also counted against the
// limit, so an underestimate still stops with ResourceError before memory runs out.

#include "fractal/volume.h"

#include "util/atomic_file.h"
#include "util/error.h"
#include "fractal/julia.h"
#include "fractal/julia_batch.h"
#include "util/parallel.h"
#include "hamilton/version.h"

#include <openvdb/io/File.h>
#include <openvdb/tools/LevelSetUtil.h>
#include <openvdb/tools/SignedFloodFill.h>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <algorithm>
#include <iterator>
#include <memory>
#include <limits>
#include <mutex>
#include <sstream>
#include <vector>

namespace hamilton::fractal {

namespace {

using LeafT = openvdb::FloatTree::LeafNodeType;

constexpr int kBlockSize = 32;              ///< voxels per side of a parallel work unit
constexpr double kLipschitzSafety = 2.0;    ///< L of the culling bound (see above)
constexpr double kKnSafety = 1.0;           ///< L of the distance-to-K_N condition (see above)
constexpr double kAreaSafety = 1.5;         ///< memory estimate: fractal area growth
constexpr int kProbeSamples = 32;           ///< memory probe: samples along the longest axis

std::string fmtNumber(double v)
{
    std::ostringstream os;
    os << v;
    return os.str();
}

/// Bytes as "12.34 GiB", or "56.7 MiB" below 1 GiB.
std::string fmtBytes(double bytes)
{
    char buf[64];
    if (bytes >= double(1ull << 30)) std::snprintf(buf, sizeof(buf), "%.2f GiB", bytes / double(1ull << 30));
    else std::snprintf(buf, sizeof(buf), "%.1f MiB", bytes / double(1ull << 20));
    return buf;
}

/// Everything a block task needs, fixed for the build.
struct BuildContext {
    FractalParams fractal;
    KernelParams<float> kernelF;
    KernelParams<double> kernelD;
    bool useDouble = false;
    double h = 0;           ///< voxel size, world units
    double epsilon = 0;     ///< surface offset, world units (0 in escape mode)
    float epsilonF = 0;
    double band = 0;        ///< band · h, world units
    float bandF = 0;
    openvdb::CoordBBox box; ///< sampled voxels, inclusive
    bool dense = false;
    bool buildIterations = true;
    size_t leafLimit = 0;   ///< the memory guard's leaf budget
    std::atomic<size_t>* leafCount = nullptr;
};

/// Counters of one task, summed in a fixed order.
struct TaskStats {
    size_t voxelEvaluations = 0;
    size_t blockEvaluations = 0;
    size_t culledOutside = 0;

    void add(const TaskStats& o)
    {
        voxelEvaluations += o.voxelEvaluations;
        blockEvaluations += o.blockEvaluations;
        culledOutside += o.culledOutside;
    }
};

/// The culling value of a block: the stored value before ε at the centre p, divided
/// by the first-order growth of |z'| over the ball of radius r (see the file
/// comment), in double. Non-finite when there is no information. `toKN` receives
/// the (penalised) linearised distance to {q : |z_n(q)| ≤ R} at the escape step n,
/// a bound on the distance to K_N (the escape-time set, which d does not see).
double blockValue(const BuildContext& ctx, const Vec3d& p, double r, double* toKN)
{
    const FractalParams& f = ctx.fractal;
    const bool cube = f.formula == Formula::Z3;
    const bool escapeMode = f.surface == SurfaceMode::Escape;
    const double freeze2 = escapeMode ? kEscapeFreezeRadius * kEscapeFreezeRadius : f.bailout * f.bailout;
    Quatd z = slicePoint(f, p);
    Quatd dz(1, 0, 0, 0);
    double penalty = 1;
    bool escaped = false;
    for (int n = 0; n < f.maxIterations; ++n) {
        // |z_n(q)| ≥ |z_n| − |z'_n| r over the ball, so the factor |z|^(k−1) of the
        // derivative can grow by at most (1 + r |z'_n| / |z_n|)^(k−1) and, from
        // there on, d shrink by that factor.
        const double growth = 1.0 + r * std::sqrt(normSquared(dz) / normSquared(z));
        penalty *= cube ? growth * growth : growth;
        juliaStep(z, dz, f.c, cube);
        if (normSquared(z) > freeze2) {
            escaped = true;
            break;
        }
    }
    const double zn = std::sqrt(normSquared(z)), dzn = std::sqrt(normSquared(dz));
    const double kn = zn * (std::log(zn) - std::log(f.bailout)) / dzn;
    *toKN = kn > 0 ? kn / penalty : kn;
    if (!escaped && !escapeMode) return -std::numeric_limits<double>::infinity(); // in K_N: never outside
    const double v = escapeMode ? kn : 0.5 * zn * std::log(zn) / dzn;
    return v > 0 ? v / penalty : v;
}

/// The test of the file comment on a block's bound: every voxel escapes (no point of
/// K_N within L_K r) and every d is above the band. A non-finite value (an orbit
/// through 0) gives no information.
bool boundIsOutside(const BuildContext& ctx, double v, double toKN, double halfDiagonal)
{
    if (!std::isfinite(v) || !std::isfinite(toKN)) return false;
    return toKN >= kKnSafety * halfDiagonal && v - ctx.epsilon >= ctx.band + kLipschitzSafety * halfDiagonal;
}

/// True when the bound proves the block of `size` voxels per side at index
/// `origin` outside the band (see the file comment). `value` receives the
/// block value (> 0: the centre lies outside the set).
bool isOutside(const BuildContext& ctx, const openvdb::Coord& origin, int size, TaskStats& stats,
               double* value = nullptr)
{
    if (ctx.dense) return false;
    const double c = 0.5 * double(size - 1);
    const Vec3d centre((origin.x() + c) * ctx.h, (origin.y() + c) * ctx.h, (origin.z() + c) * ctx.h);
    const double halfDiagonal = std::sqrt(3.0) * c * ctx.h;
    ++stats.blockEvaluations;
    double toKN = 0;
    const double v = blockValue(ctx, centre, halfDiagonal, &toKN);
    if (value) *value = v;
    const bool outside = boundIsOutside(ctx, v, toKN, halfDiagonal);
    if (outside) ++stats.culledOutside;
    return outside;
}

/// The values of one leaf while it is evaluated, on the stack: the leaf nodes are
/// allocated only for leaves with an active voxel, filled by one copy (no fill
/// value written first, no allocation and free for the many leaves that end empty).
struct LeafScratch {
    alignas(64) float values[LeafT::SIZE];     ///< surface values (background +band)
    alignas(64) float iterations[LeafT::SIZE]; ///< smooth escape count (background 0)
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

/// Evaluates the 4³ voxels at `origin` (inside the leaf of `leaf`) and stores them;
/// marks the voxels of the box above −band (not inside) in `notInside`.
template <typename T>
void evaluateSubBlock(const BuildContext& ctx, const KernelParams<T>& kernel, const openvdb::Coord& origin,
                      LeafScratch& leaf, LeafT::NodeMaskType& notInside, TaskStats& stats)
{
    BatchResult<T> res;
    evaluateSubBlockPoints(ctx, kernel, origin, res, stats);
    const float bg = ctx.bandF;
    for (int a = 0, l = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b)
            for (int c = 0; c < 4; ++c, ++l) {
                const openvdb::Coord ijk(origin.x() + a, origin.y() + b, origin.z() + c);
                if (!ctx.box.isInside(ijk)) continue;
                const openvdb::Index offset = LeafT::coordToOffset(ijk);
                const float s = float(res.distance[l]) - ctx.epsilonF;
                if (s < bg && s > -bg) {
                    leaf.values[offset] = s;
                    leaf.iterations[offset] = float(res.smoothIterations[l]);
                    leaf.active.setOn(offset);
                    notInside.setOn(offset);
                } else if (s <= -bg) {
                    leaf.values[offset] = -bg;
                } else {
                    notInside.setOn(offset); // outside (the leaf's fill value)
                }
            }
}

/// evaluateSubBlock for a sub-block wholly inside the box: every one of its 64 voxels
/// is written (value clamped to ±band, iterations where active, 0 elsewhere) and its
/// mask bits set a word at a time, without a branch per voxel. The same values and
/// masks as evaluateSubBlock (with the leaf filled before): NaN stays outside (bg).
template <typename T>
void evaluateWholeSubBlock(const BuildContext& ctx, const KernelParams<T>& kernel, const openvdb::Coord& origin,
                           LeafScratch& leaf, LeafT::NodeMaskType& notInside, TaskStats& stats)
{
    BatchResult<T> res;
    evaluateSubBlockPoints(ctx, kernel, origin, res, stats);
    const float bg = ctx.bandF;
    const int x0 = origin.x() & 7, y0 = origin.y() & 7, z0 = origin.z() & 7;
    for (int a = 0, l = 0; a < 4; ++a) {
        uint64_t active = 0, above = 0; // bit 8 y + z of word x0 + a
        for (int b = 0; b < 4; ++b) {
            const int base = ((x0 + a) << 6) | ((y0 + b) << 3) | z0;
            for (int c = 0; c < 4; ++c, ++l) {
                const float s = float(res.distance[l]) - ctx.epsilonF;
                const bool isActive = s < bg && s > -bg;
                const bool below = s <= -bg;
                leaf.values[base + c] = below ? -bg : isActive ? s : bg;
                leaf.iterations[base + c] = isActive ? float(res.smoothIterations[l]) : 0.0f;
                const int bit = ((y0 + b) << 3) | (z0 + c);
                active |= uint64_t(isActive) << bit;
                above |= uint64_t(!below) << bit;
            }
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
            }
        }
}

/// What evaluating one leaf gave.
struct LeafResult {
    LeafT* surface = nullptr;    ///< null when no voxel is active
    LeafT* iterations = nullptr;
    uint32_t neighbours = 0;     ///< bit 9(dx+1) + 3(dy+1) + (dz+1): continue into that neighbour
    TaskStats stats;
};

/// Evaluates the leaf at `origin` (its eight 4³ sub-blocks).
LeafResult evaluateLeaf(const BuildContext& ctx, const openvdb::Coord& origin)
{
    LeafResult r;
    thread_local LeafScratch leaf;
    leaf.active.setOff(); // the values: every sub-block below is written or filled
    LeafT::NodeMaskType notInside; // voxels of the box above −band
    // The bound of the eight 4³ sub-blocks, in one batch (isOutside's test).
    bool inBox[kBoundBatch], outside[kBoundBatch] = {};
    {
        BoundPoints centres;
        for (int n = 0; n < kBoundBatch; ++n) {
            const openvdb::Coord o = origin.offsetBy(4 * (n >> 2), 4 * ((n >> 1) & 1), 4 * (n & 1));
            inBox[n] = ctx.box.hasOverlap(openvdb::CoordBBox(o, o.offsetBy(3)));
            centres.x[n] = (o.x() + 1.5) * ctx.h;
            centres.y[n] = (o.y() + 1.5) * ctx.h;
            centres.z[n] = (o.z() + 1.5) * ctx.h;
        }
        if (!ctx.dense) {
            const double halfDiagonal = std::sqrt(3.0) * 1.5 * ctx.h;
            BoundResult bound;
            evaluateBounds(ctx.kernelD, centres, halfDiagonal, bound);
            for (int n = 0; n < kBoundBatch; ++n) {
                if (!inBox[n]) continue;
                ++r.stats.blockEvaluations;
                outside[n] = boundIsOutside(ctx, bound.value[n], bound.toKN[n], halfDiagonal);
                if (outside[n]) ++r.stats.culledOutside;
            }
        }
    }
    for (int a = 0; a < 8; a += 4)
        for (int b = 0; b < 8; b += 4)
            for (int c = 0; c < 8; c += 4) {
                const openvdb::Coord o = origin.offsetBy(a, b, c);
                const int n = (a / 4) * 4 + (b / 4) * 2 + c / 4;
                if (inBox[n] && !outside[n] && ctx.box.isInside(openvdb::CoordBBox(o, o.offsetBy(3)))) {
                    if (ctx.useDouble)
                        evaluateWholeSubBlock(ctx, ctx.kernelD, o, leaf, notInside, r.stats);
                    else
                        evaluateWholeSubBlock(ctx, ctx.kernelF, o, leaf, notInside, r.stats);
                    continue;
                }
                fillSubBlock(ctx, o, leaf);
                if (!inBox[n]) continue;
                if (outside[n]) {
                    for (int i = 0; i < 4; ++i)
                        for (int j = 0; j < 4; ++j)
                            for (int k = 0; k < 4; ++k) {
                                const openvdb::Coord ijk = o.offsetBy(i, j, k);
                                if (ctx.box.isInside(ijk)) notInside.setOn(LeafT::coordToOffset(ijk));
                            }
                    continue;
                }
                if (ctx.useDouble)
                    evaluateSubBlock(ctx, ctx.kernelD, o, leaf, notInside, r.stats);
                else
                    evaluateSubBlock(ctx, ctx.kernelF, o, leaf, notInside, r.stats);
            }
    // The neighbours (faces, edges, corners) into which the region above −band,
    // 26-connected, can continue: those whose shared boundary holds such a voxel.
    // Word w of the mask holds x = w; bit 8 y + z within it.
    uint64_t words[8];
    for (int w = 0; w < 8; ++w) words[w] = notInside.getWord<uint64_t>(w);
    const uint64_t yMask[3] = {0xffull, ~0ull, 0xffull << 56};
    const uint64_t zMask[3] = {0x0101010101010101ull, ~0ull, 0x8080808080808080ull};
    for (int d = 0; d < 27; ++d) {
        if (d == 13) continue; // the leaf itself
        const int dx = d / 9, dy = (d / 3) % 3, dz = d % 3; // 0, 1, 2 for −1, 0, +1
        const uint64_t m = yMask[dy] & zMask[dz];
        const int x0 = dx == 2 ? 7 : 0, x1 = dx == 0 ? 0 : 7;
        bool any = false;
        for (int x = x0; x <= x1 && !any; ++x) any = (words[x] & m) != 0;
        if (any) r.neighbours |= uint32_t(1) << d;
    }
    if (leaf.active.isOff()) return r; // no active voxel
    if (ctx.leafCount->fetch_add(1) + 1 > ctx.leafLimit)
        throw ResourceError("volume: the build exceeded its memory budget of " +
                            std::to_string(ctx.leafLimit) +
                            " leaf nodes (the limit is set by volume.memory_limit); "
                            "use a coarser voxel size or smaller bounds");
    auto makeLeaf = [&](const float* values, float background) {
        std::unique_ptr<LeafT> node(new LeafT(openvdb::PartialCreate(), origin, background, false));
        node->buffer().allocate(); // uninitialised: every value is copied below
        std::memcpy(node->buffer().data(), values, sizeof(float) * LeafT::SIZE);
        node->setValueMask(leaf.active);
        return node;
    };
    std::unique_ptr<LeafT> surface = makeLeaf(leaf.values, ctx.bandF);
    if (ctx.buildIterations) r.iterations = makeLeaf(leaf.iterations, 0.0f).release();
    r.surface = surface.release();
    return r;
}

/// The lattice of leaves over the index box: one state byte per leaf.
struct LeafLattice {
    enum : uint8_t { Culled = 0, Candidate = 1, Visited = 2, Seed = 3 };
    openvdb::Coord origin; ///< index of the first leaf (multiple of 8)
    int nx = 0, ny = 0, nz = 0;
    std::vector<uint8_t> state;

    size_t index(int i, int j, int k) const { return (size_t(i) * ny + j) * nz + k; }
    bool contains(int i, int j, int k) const
    {
        return i >= 0 && j >= 0 && k >= 0 && i < nx && j < ny && k < nz;
    }
    openvdb::Coord leafOrigin(int i, int j, int k) const { return origin.offsetBy(8 * i, 8 * j, 8 * k); }
};

/// Pass 1 for one block of `size` voxels: marks the leaves not culled as candidates.
void markCandidates(const BuildContext& ctx, LeafLattice& lattice, const openvdb::Coord& origin, int size,
                    TaskStats& stats)
{
    if (!ctx.box.hasOverlap(openvdb::CoordBBox(origin, origin.offsetBy(size - 1)))) return;
    double v = 0;
    if (isOutside(ctx, origin, size, stats, &v)) return;
    if (size == 8) {
        // A leaf whose centre lies outside the set (v > 0) seeds the surface
        // following even when enclosed: pockets of escaping points are not missed.
        const openvdb::Coord d = origin - lattice.origin;
        lattice.state[lattice.index(d.x() / 8, d.y() / 8, d.z() / 8)] =
            v > 0 ? LeafLattice::Seed : LeafLattice::Candidate;
        return;
    }
    const int half = size / 2;
    for (int a = 0; a < size; a += half)
        for (int b = 0; b < size; b += half)
            for (int c = 0; c < size; c += half)
                markCandidates(ctx, lattice, origin.offsetBy(a, b, c), half, stats);
}

int floorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

BuildContext makeContext(const FractalParams& fractal, const VolumeParams& volume)
{
    BuildContext ctx;
    ctx.fractal = fractal;
    ctx.kernelF = KernelParams<float>::make(fractal);
    ctx.kernelD = KernelParams<double>::make(fractal);
    ctx.useDouble = needsDouble(fractal);
    ctx.h = volume.voxelSize;
    ctx.epsilon = fractal.surface == SurfaceMode::Escape ? 0.0 : fractal.epsilonFor(volume.voxelSize);
    ctx.epsilonF = float(ctx.epsilon);
    ctx.band = volume.band * volume.voxelSize;
    ctx.bandF = float(ctx.band);
    ctx.box = indexBoundsFor(volume);
    return ctx;
}

/// Bytes of one leaf node of a float tree (the node, and its value buffer on the heap).
constexpr size_t kLeafBytes = sizeof(LeafT) + LeafT::SIZE * sizeof(float);

} // namespace

void validate(const FractalParams& f, const VolumeParams& v)
{
    if (!std::isfinite(v.voxelSize) || v.voxelSize <= 0)
        throw ValueError("volume: voxel_size must be a positive number of world units, got " +
                         fmtNumber(v.voxelSize));
    if (!v.boundsMin.isFinite() || !v.boundsMax.isFinite())
        throw ValueError("volume: bounds must be finite");
    for (int i = 0; i < 3; ++i)
        if (!(v.boundsMax[i] > v.boundsMin[i])) {
            std::ostringstream os;
            os << "volume: bounds are empty: min " << v.boundsMin << " is not below max " << v.boundsMax
               << " on every axis";
            throw ValueError(os.str());
        }
    if (v.band < 1)
        throw ValueError("volume: band must be at least 1 voxel, got " + std::to_string(v.band));
    if (!f.c.isFinite()) {
        std::ostringstream os;
        os << "fractal: c must be finite, got " << f.c;
        throw ValueError(os.str());
    }
    if (!std::isfinite(f.slice))
        throw ValueError("fractal: slice must be finite, got " + fmtNumber(f.slice));
    if (f.maxIterations < 1)
        throw ValueError("fractal: max_iterations must be at least 1, got " +
                         std::to_string(f.maxIterations));
    if (!std::isfinite(f.bailout) || f.bailout <= 1)
        throw ValueError("fractal: bailout must be a number above 1, got " + fmtNumber(f.bailout));
    if (!std::isfinite(f.epsilon))
        throw ValueError("fractal: epsilon must be finite, got " + fmtNumber(f.epsilon));
    if (!f.sliceLeft.isFinite() || !f.sliceRight.isFinite() || f.sliceLeft.isZero() ||
        f.sliceRight.isZero())
        throw ValueError("fractal: the slice rotation needs two finite, non-zero quaternions");
    const openvdb::CoordBBox box = indexBoundsFor(v);
    if (box.empty())
        throw ValueError("volume: the bounds hold no voxel centre at voxel_size " +
                         fmtNumber(v.voxelSize));
}

openvdb::CoordBBox indexBoundsFor(const VolumeParams& v)
{
    // Voxel i covers the centre i·h; take the centres in [min, max) with a tolerance
    // of 1e-9 voxels so that bounds on the lattice are not lost to rounding.
    openvdb::Coord lo, hi;
    for (int i = 0; i < 3; ++i) {
        const double a = std::ceil(v.boundsMin[i] / v.voxelSize - 1e-9);
        const double b = std::ceil(v.boundsMax[i] / v.voxelSize - 1e-9) - 1;
        const double limit = double(1 << 30);
        if (!(std::fabs(a) < limit && std::fabs(b) < limit))
            throw ValueError("volume: the bounds span too many voxels at voxel_size " +
                             fmtNumber(v.voxelSize));
        lo[i] = int(a);
        hi[i] = int(b);
    }
    return openvdb::CoordBBox(lo, hi);
}

size_t memoryLimitBytes(const VolumeParams& volume)
{
    if (volume.memoryLimitGiB > 0) return size_t(volume.memoryLimitGiB * double(1ull << 30));
    const long pages = sysconf(_SC_PHYS_PAGES);
    const long pageSize = sysconf(_SC_PAGE_SIZE);
    if (pages <= 0 || pageSize <= 0) return size_t(8) << 30; // unknown: assume 16 GiB of RAM
    return size_t(pages) * size_t(pageSize) / 2;
}

size_t estimateVolumeBytes(const FractalParams& fractal, const VolumeParams& volume)
{
    validate(fractal, volume);
    const BuildContext ctx = makeContext(fractal, volume);
    const Vec3d extent = volume.boundsMax - volume.boundsMin;
    const double H = std::max(extent.x, std::max(extent.y, extent.z)) / kProbeSamples;
    int n[3];
    for (int i = 0; i < 3; ++i) n[i] = std::max(1, int(std::ceil(extent[i] / H)));
    const size_t total = size_t(n[0]) * n[1] * n[2];
    const double shell = 0.5 * std::max(H, ctx.band);
    size_t count = 0;
    BatchPoints<double> in;
    BatchResult<double> res;
    for (size_t base = 0; base < total; base += kBatchSize) {
        const int m = int(std::min<size_t>(kBatchSize, total - base));
        for (int l = 0; l < kBatchSize; ++l) {
            const size_t idx = base + size_t(std::min(l, m - 1));
            const size_t i = idx / (size_t(n[1]) * n[2]), j = (idx / n[2]) % n[1], k = idx % n[2];
            in.x[l] = volume.boundsMin.x + (double(i) + 0.5) * H;
            in.y[l] = volume.boundsMin.y + (double(j) + 0.5) * H;
            in.z[l] = volume.boundsMin.z + (double(k) + 0.5) * H;
        }
        evaluateBatch(ctx.kernelD, in, res);
        for (int l = 0; l < m; ++l)
            if (std::fabs(res.distance[l] - ctx.epsilon) < shell) ++count;
    }
    const double area = kAreaSafety * std::max(1.0, double(count)) * H * H * (H / (2 * shell));
    const double a = 8 * ctx.h;
    const double thickness = (2.0 * volume.band + 1.0) * ctx.h;
    const double leaves = area * (thickness + 1.5 * a) / (a * a * a);
    // Three grids plus the fog conversion's copy; internal nodes (16³ children of
    // 8-byte entries per 128³ region) in proportion.
    const double bytesPerLeaf = 4.0 * (kLeafBytes + 2 * sizeof(void*));
    const double nodes = area * (thickness + 1.5 * 16 * a) / std::pow(16 * a, 3);
    const double bytes = leaves * bytesPerLeaf + 3.0 * nodes * (4096.0 * 12.0);
    return size_t(std::min(bytes, 1e19));
}

Volume buildVolume(const FractalParams& fractal, const VolumeParams& volume, const BuildOptions& options)
{
    const auto t0 = std::chrono::steady_clock::now();
    validate(fractal, volume);
    BuildContext ctx = makeContext(fractal, volume);
    ctx.dense = options.dense;
    ctx.buildIterations = options.buildIterations;

    const size_t limit = memoryLimitBytes(volume);
    size_t estimate = 0;
    if (options.checkMemory) {
        estimate = estimateVolumeBytes(fractal, volume);
        if (estimate > limit)
            throw ResourceError("volume: the build needs an estimated " + fmtBytes(double(estimate)) +
                                ", above the memory limit of " + fmtBytes(double(limit)) +
                                " (volume.memory_limit; default half the physical memory)");
    }
    std::atomic<size_t> leafCount{0};
    ctx.leafCount = &leafCount;
    const double perLeaf = (options.buildIterations ? 2.0 : 1.0) * (options.buildDensity ? 2.0 : 1.0) *
                           double(kLeafBytes + 2 * sizeof(void*));
    ctx.leafLimit = options.checkMemory ? size_t(double(limit) / perLeaf)
                                        : std::numeric_limits<size_t>::max();

    // The leaf lattice, and the 32³ blocks (4³ leaves) that cover it.
    LeafLattice lattice;
    const openvdb::Coord lo = ctx.box.min(), hi = ctx.box.max();
    lattice.origin = openvdb::Coord(floorDiv(lo.x(), 8) * 8, floorDiv(lo.y(), 8) * 8, floorDiv(lo.z(), 8) * 8);
    lattice.nx = floorDiv(hi.x(), 8) - lattice.origin.x() / 8 + 1;
    lattice.ny = floorDiv(hi.y(), 8) - lattice.origin.y() / 8 + 1;
    lattice.nz = floorDiv(hi.z(), 8) - lattice.origin.z() / 8 + 1;
    lattice.state.assign(size_t(lattice.nx) * lattice.ny * lattice.nz, LeafLattice::Culled);
    std::vector<openvdb::Coord> blocks;
    const int nb = kBlockSize / 8;
    for (int i = 0; i < lattice.nx; i += nb)
        for (int j = 0; j < lattice.ny; j += nb)
            for (int k = 0; k < lattice.nz; k += nb) blocks.push_back(lattice.leafOrigin(i, j, k));

    // Pass 1: candidates (blocks of the lattice write disjoint state bytes).
    std::vector<TaskStats> blockStats(blocks.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
            markCandidates(ctx, lattice, blocks[i], kBlockSize, blockStats[i]);
        }
    });

    // Pass 2: the seeds (all candidates when dense), then waves of leaves.
    std::vector<size_t> wave;
    for (int i = 0; i < lattice.nx; ++i)
        for (int j = 0; j < lattice.ny; ++j)
            for (int k = 0; k < lattice.nz; ++k) {
                const size_t idx = lattice.index(i, j, k);
                if (lattice.state[idx] == LeafLattice::Seed) {
                    wave.push_back(idx);
                    continue;
                }
                if (lattice.state[idx] != LeafLattice::Candidate) continue;
                bool seed = ctx.dense;
                const int nbr[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
                for (int n = 0; n < 6 && !seed; ++n) {
                    const int a = i + nbr[n][0], b = j + nbr[n][1], c = k + nbr[n][2];
                    seed = !lattice.contains(a, b, c) ||
                           lattice.state[lattice.index(a, b, c)] == LeafLattice::Culled;
                }
                if (seed) wave.push_back(idx);
            }
    for (size_t idx : wave) lattice.state[idx] = LeafLattice::Visited;

    std::vector<LeafResult> results; // every evaluated leaf, in wave order
    auto freeAll = [&results](std::vector<LeafResult>& more) {
        for (std::vector<LeafResult>* list : {&results, &more})
            for (LeafResult& r : *list) {
                delete r.surface;
                delete r.iterations;
                r.surface = r.iterations = nullptr;
            }
    };
    while (!wave.empty()) {
        std::vector<LeafResult> waveResults(wave.size());
        try {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, wave.size(), 4), [&](const tbb::blocked_range<size_t>& r) {
            for (size_t w = r.begin(); w != r.end(); ++w) {
                const size_t idx = wave[w];
                const int i = int(idx / (size_t(lattice.ny) * lattice.nz));
                const int j = int((idx / lattice.nz) % lattice.ny);
                const int k = int(idx % lattice.nz);
                waveResults[w] = evaluateLeaf(ctx, lattice.leafOrigin(i, j, k));
            }
        });
        } catch (...) {
            freeAll(waveResults);
            throw;
        }
        std::vector<size_t> next;
        for (size_t w = 0; w < wave.size(); ++w) {
            const uint32_t neighbours = waveResults[w].neighbours;
            if (!neighbours) continue;
            const size_t idx = wave[w];
            const int i = int(idx / (size_t(lattice.ny) * lattice.nz));
            const int j = int((idx / lattice.nz) % lattice.ny);
            const int k = int(idx % lattice.nz);
            for (int d = 0; d < 27; ++d) {
                if (!(neighbours & (uint32_t(1) << d))) continue;
                const int a = i + d / 9 - 1, b = j + (d / 3) % 3 - 1, c = k + d % 3 - 1;
                if (!lattice.contains(a, b, c)) continue;
                uint8_t& st = lattice.state[lattice.index(a, b, c)];
                if (st != LeafLattice::Candidate) continue;
                st = LeafLattice::Visited;
                next.push_back(lattice.index(a, b, c));
            }
        }
        for (LeafResult& r : waveResults) results.push_back(r);
        wave.swap(next);
    }

    Volume result;
    result.voxelSize = ctx.h;
    result.indexBounds = ctx.box;
    const openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(ctx.h);
    const std::string creator = std::string("hamilton ") + kVersion;

    openvdb::FloatGrid::Ptr surface = openvdb::FloatGrid::create(ctx.bandF);
    openvdb::FloatGrid::Ptr iterations =
        options.buildIterations ? openvdb::FloatGrid::create(0.0f) : openvdb::FloatGrid::Ptr();
    BuildStats& stats = result.stats;
    for (const TaskStats& t : blockStats) {
        stats.voxelEvaluations += t.voxelEvaluations;
        stats.blockEvaluations += t.blockEvaluations;
        stats.blocksCulledOutside += t.culledOutside;
    }
    for (LeafResult& r : results) {
        if (r.surface) surface->tree().addLeaf(r.surface);
        if (r.iterations) {
            if (iterations) iterations->tree().addLeaf(r.iterations);
            else delete r.iterations;
        }
        r.surface = r.iterations = nullptr;
        stats.voxelEvaluations += r.stats.voxelEvaluations;
        stats.blockEvaluations += r.stats.blockEvaluations;
        stats.blocksCulledOutside += r.stats.culledOutside;
        if (!r.surface && !r.neighbours) ++stats.leavesWhollyInside;
    }
    for (uint8_t st : lattice.state)
        if (st == LeafLattice::Candidate) ++stats.leavesSkippedInside;
    // Interior tiles: the sign of every tile from its neighbours; leaf values keep
    // the signs the kernel computed (minLevel 1).
    openvdb::tools::signedFloodFill(surface->tree(), true, 1, 1);

    surface->setName("surface");
    surface->setGridClass(openvdb::GRID_LEVEL_SET);
    surface->setTransform(xform);
    surface->setCreator(creator);
    result.surface = surface;
    if (iterations) {
        iterations->setName("iterations");
        iterations->setGridClass(openvdb::GRID_UNKNOWN);
        iterations->setTransform(xform->copy());
        iterations->setCreator(creator);
        result.iterations = iterations;
    }
    if (options.buildDensity) {
        openvdb::FloatGrid::Ptr density = surface->deepCopy();
        openvdb::tools::sdfToFogVolume(*density);
        density->setName("density");
        density->setGridClass(openvdb::GRID_FOG_VOLUME);
        density->setCreator(creator);
        result.density = density;
    }

    stats.activeVoxels = surface->activeVoxelCount();
    stats.leafCount = surface->tree().leafCount();
    stats.estimatedBytes = estimate;
    stats.memoryBytes = surface->memUsage() + (result.density ? result.density->memUsage() : 0) +
                        (result.iterations ? result.iterations->memUsage() : 0);
    stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
}

} // namespace hamilton::fractal
