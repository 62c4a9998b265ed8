// The culling bound, and pass 1 of the volume builder: outside culling (culling.h).
//
// Pass 1 is TBB-parallel over 32³ blocks: each block is walked as an octree
// 32³ → 16³ → 8³, and a block the bound below proves outside the band is dropped.
// The leaves that survive are the candidates of the surface following
// (surface_following.cpp); inside an evaluated leaf, leaf_evaluation.cpp tests its
// 4³ sub-blocks with the same bound.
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

#include "fractal/culling.h"

#include "util/interrupt.h"

#include "fractal/julia.h"
#include "util/parallel.h"

#include <limits>

namespace hamilton::fractal::detail {

namespace {

constexpr int kBlockSize = 32; ///< voxels per side of a parallel work unit

/// The culling value of a block: the stored value before ε at the centre p, divided
/// by the first-order growth of |z'| over the ball of radius r (see the file
/// comment), in double. Non-finite when there is no information. `toKN` receives
/// the (penalised) linearised distance to {q : |z_n(q)| ≤ R} at the escape step n,
/// a bound on the distance to K_N (the escape-time set, which d does not see).
template <typename Form>
double blockValueWith(const Form& form, const BuildContext& ctx, const Vec3d& p, double r, double* toKN)
{
    const FractalParams& f = ctx.fractal;
    const bool escapeMode = f.surface == SurfaceMode::Escape;
    const EscapeLimits limits = escapeLimits(f);
    const double freeze = escapeMode ? escapeFreezeRadius(form) : limits.bailout;
    const double freeze2 = freeze * freeze;
    Quatd z = slicePoint(f, p);
    Quatd dz(form.derivativeStart(), 0, 0, 0);
    double penalty = 1;
    bool escaped = false;
    for (int n = 0; n < limits.iterations; ++n) {
        // |z_n(q)| ≥ |z_n| − |z'_n| r over the ball, so the factor |z|^(k−1) of the
        // derivative can grow by at most (1 + r |z'_n| / |z_n|)^(k−1) (the formula's
        // penalty) and, from there on, d shrink by that factor.
        const double growth = 1.0 + r * std::sqrt(normSquared(dz) / normSquared(z));
        penalty *= form.penalty(growth);
        form.step(z, dz, f.c);
        if (normSquared(z) > freeze2) {
            escaped = true;
            break;
        }
    }
    const double zn = std::sqrt(normSquared(z)), dzn = std::sqrt(normSquared(dz));
    const double kn = zn * (std::log(zn) - std::log(limits.bailout)) / dzn;
    *toKN = kn > 0 ? kn / penalty : kn;
    if (!escaped && !escapeMode) return -std::numeric_limits<double>::infinity(); // in K_N: never outside
    const double v = escapeMode ? kn : 0.5 * zn * std::log(zn) / dzn;
    return v > 0 ? v / penalty : v;
}

double blockValue(const BuildContext& ctx, const Vec3d& p, double r, double* toKN)
{
    return withFormula(ctx.fractal, [&](const auto& form) { return blockValueWith(form, ctx, p, r, toKN); });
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

/// Pass 1 for one block of `size` voxels: marks the leaves not culled as candidates.
void markBlock(const BuildContext& ctx, LeafLattice& lattice, const openvdb::Coord& origin, int size,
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
                markBlock(ctx, lattice, origin.offsetBy(a, b, c), half, stats);
}

} // namespace

std::vector<TaskStats> markCandidates(const BuildContext& ctx, LeafLattice& lattice)
{
    // The 32³ blocks (4³ leaves) that cover the lattice; they write disjoint state bytes.
    std::vector<openvdb::Coord> blocks;
    const int nb = kBlockSize / 8;
    for (int i = 0; i < lattice.nx; i += nb)
        for (int j = 0; j < lattice.ny; j += nb)
            for (int k = 0; k < lattice.nz; k += nb) blocks.push_back(lattice.leafOrigin(i, j, k));
    std::vector<TaskStats> blockStats(blocks.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
            checkInterrupt(ctx.interrupter);
            markBlock(ctx, lattice, blocks[i], kBlockSize, blockStats[i]);
        }
    });
    return blockStats;
}

} // namespace hamilton::fractal::detail
