// The tiled, TBB-parallel volume builder (see volume.h).
//
// The build has three passes over the lattice of 8³ leaves covering the index box
// (build_context.h), each in a file of its own with its derivation:
//  1. Outside culling, TBB-parallel over 32³ blocks (culling.cpp): each block is
//     walked as an octree 32³ → 16³ → 8³, and a block the culling bound proves
//     outside the band is dropped. The leaves that survive are the candidates.
//  2. Surface following from the outside (surface_following.cpp): waves of
//     candidate leaves, each wave evaluated in parallel, that follow the region above
//     −band from the seeds; candidates no wave reaches are interior and never
//     evaluated.
//  3. Inside an evaluated leaf (leaf_evaluation.cpp), each 4³ sub-block (one kernel
//     batch of 64 voxels) is tested with the same bound and skipped when outside.
// The leaves are then inserted into one tree in the order of the waves, which
// depends only on the parameters, so the grid is identical for any number of
// threads (grid_assembly.cpp). A memory guard (memory_guard.cpp) refuses builds
// estimated above the limit and stops one whose leaves outgrow it.

#include "fractal/volume.h"

#include "fractal/build_context.h"
#include "fractal/culling.h"
#include "fractal/formula.h"
#include "fractal/grid_assembly.h"
#include "fractal/leaf_evaluation.h"
#include "fractal/memory_guard.h"
#include "fractal/surface_following.h"

#include <atomic>
#include <chrono>
#include <vector>

namespace hamilton::fractal {

std::optional<OrbitTrap> orbitTrapFor(const MaterialParams& m)
{
    if (m.colorMode != ColorMode::OrbitTrap) return std::nullopt;
    OrbitTrap t;
    t.isPlane = m.trapShape == TrapShape::Plane;
    t.point = m.trapPoint;
    const double len = norm(m.trapNormal);
    t.normal = len > 0 ? m.trapNormal / len : Quatd(1, 0, 0, 0);
    return t;
}

Volume buildVolume(const FractalParams& fractal, const VolumeParams& volume, const BuildOptions& options)
{
    const auto t0 = std::chrono::steady_clock::now();
    validate(fractal, volume);
    detail::BuildContext ctx = detail::makeContext(fractal, volume);
    // No culling bound without polynomial growth (the hypercomplex functions, formula.h).
    ctx.dense = options.dense || !formulaIsPolynomial(fractal);
    ctx.buildIterations = options.buildIterations;
    ctx.interrupter = options.interrupter;
    // The smooth count only fills the iterations grid (and its surface samples).
    ctx.kernelF.smoothCount = ctx.kernelD.smoothCount = options.buildIterations;
    if (options.orbitTrap) {
        ctx.buildOrbitTrap = true;
        ctx.kernelF.setTrap(*options.orbitTrap);
        ctx.kernelD.setTrap(*options.orbitTrap);
    }

    const size_t limit = memoryLimitBytes(volume);
    const size_t estimate = options.checkMemory ? detail::checkMemoryEstimate(fractal, volume, limit) : 0;
    std::atomic<size_t> leafCount{0};
    ctx.leafCount = &leafCount;
    ctx.leafLimit = detail::leafBudget(limit, options);
    detail::SurfaceSamples samples;
    ctx.samples = &samples;

    detail::LeafLattice lattice(ctx.box);
    const std::vector<detail::TaskStats> blockStats = detail::markCandidates(ctx, lattice);
    std::vector<detail::LeafResult> leaves = detail::followSurface(ctx, lattice);
    Volume result = detail::assembleVolume(ctx, options, lattice, blockStats, leaves);

    result.stats.estimatedBytes = estimate;
    result.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
}

} // namespace hamilton::fractal
