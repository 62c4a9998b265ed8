// Assembling the volume's grids from the evaluated leaves (grid_assembly.h).
//
// The leaves go into one tree in the order of the waves, which depends only on the
// parameters, so the grid is identical for any number of threads. The interior
// tiles are the leaves the build knows to be inside (assembleVolume); `density` is the fog conversion
// of a copy of `surface`, and `iterations` (and `orbit_trap`) share its active
// topology. The value ranges are percentiles, selected with nth_element, of the
// values at the surface's crossings that the leaves collected (SurfaceSamples in
// leaf_evaluation.h): a percentile depends on their multiset only, so it too is the
// same for any thread count.

#include "fractal/grid_assembly.h"

#include "hamilton/version.h"

#include <openvdb/tools/LevelSetUtil.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace hamilton::fractal::detail {

namespace {

constexpr double kRangeLow = 0.02, kRangeHigh = 0.98; ///< the percentiles of a value range

/// The 2nd and 98th percentiles of `values` (empty when there are none, or when they
/// are equal).
ValueRange robustRange(std::vector<float> values)
{
    ValueRange r;
    if (values.empty()) return r;
    const auto at = [&](double q) {
        const size_t k = std::min(values.size() - 1, size_t(q * double(values.size() - 1) + 0.5));
        std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(k), values.end());
        return double(values[k]);
    };
    r.low = at(kRangeLow);
    r.high = at(kRangeHigh);
    return r;
}

/// Sums the counters of pass 1 (per block) and of the evaluated leaves, in order,
/// and counts the wholly inside and the skipped leaves.
void addBuildStats(const LeafLattice& lattice, const std::vector<TaskStats>& blockStats,
                   const std::vector<LeafResult>& leaves, BuildStats& stats)
{
    for (const TaskStats& t : blockStats) {
        stats.voxelEvaluations += t.voxelEvaluations;
        stats.blockEvaluations += t.blockEvaluations;
        stats.blocksCulledOutside += t.culledOutside;
    }
    for (const LeafResult& r : leaves) {
        stats.voxelEvaluations += r.stats.voxelEvaluations;
        stats.blockEvaluations += r.stats.blockEvaluations;
        stats.blocksCulledOutside += r.stats.culledOutside;
        if (!r.surface && !r.neighbours) ++stats.leavesWhollyInside;
    }
    for (uint8_t st : lattice.state)
        if (st == LeafLattice::Candidate) ++stats.leavesSkippedInside;
}

/// Names the grid and sets its class, transform and creator.
void describe(openvdb::FloatGrid& grid, const char* name, openvdb::GridClass gridClass,
              const openvdb::math::Transform::Ptr& xform)
{
    grid.setName(name);
    grid.setGridClass(gridClass);
    grid.setTransform(xform);
    grid.setCreator(std::string("hamilton ") + kVersion);
}

} // namespace

Volume assembleVolume(const BuildContext& ctx, const BuildOptions& options, const LeafLattice& lattice,
                      const std::vector<TaskStats>& blockStats, std::vector<LeafResult>& leaves)
{
    Volume result;
    result.voxelSize = ctx.h;
    result.indexBounds = ctx.box;
    BuildStats& stats = result.stats;
    addBuildStats(lattice, blockStats, leaves, stats);

    openvdb::FloatGrid::Ptr surface = openvdb::FloatGrid::create(ctx.bandF);
    openvdb::FloatGrid::Ptr iterations =
        options.buildIterations ? openvdb::FloatGrid::create(0.0f) : openvdb::FloatGrid::Ptr();
    openvdb::FloatGrid::Ptr orbitTrap = ctx.buildOrbitTrap ? openvdb::FloatGrid::create(0.0f) : openvdb::FloatGrid::Ptr();
    if (iterations && ctx.samples) result.iterationsRange = robustRange(gatherSamples(ctx.samples->iterations));
    if (orbitTrap && ctx.samples) result.orbitTrapRange = robustRange(gatherSamples(ctx.samples->orbitTrap));
    for (LeafResult& r : leaves) {
        if (r.surface) surface->tree().addLeaf(r.surface.release());
        if (r.iterations && iterations) iterations->tree().addLeaf(r.iterations.release());
        if (r.orbitTrap && orbitTrap) orbitTrap->tree().addLeaf(r.orbitTrap.release());
        r.iterations.reset();
        r.orbitTrap.reset();
    }
    // Interior tiles, from what the build knows: the candidates that the surface
    // following never reached (enclosed by wholly inside leaves) and the evaluated
    // leaves with every voxel inside. Everything else without a leaf is outside
    // (the background, +band). A signed flood fill, which this replaces, guesses a
    // tile's sign from the neighbouring child before it in z order; a leaf culled
    // as outside (culling.cpp) right after a leaf ending inside became an inside
    // tile beside voxels at +band: a false wall, and a hole in the mesh of the
    // classic set at 512^3 (26 boundary edges).
    const float inside = -ctx.bandF;
    for (size_t idx = 0; idx < lattice.state.size(); ++idx) {
        if (lattice.state[idx] != LeafLattice::Candidate) continue;
        const openvdb::Coord p = lattice.position(idx);
        surface->tree().addTile(1, lattice.leafOrigin(p.x(), p.y(), p.z()), inside, false);
    }
    for (const LeafResult& r : leaves)
        if (r.wholeInside) surface->tree().addTile(1, r.origin, inside, false);
    surface->tree().prune(); // uniform interior regions become one tile of a larger node

    const openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(ctx.h);
    describe(*surface, "surface", openvdb::GRID_LEVEL_SET, xform);
    result.surface = surface;
    if (iterations) {
        describe(*iterations, "iterations", openvdb::GRID_UNKNOWN, xform->copy());
        result.iterations = iterations;
    }
    if (orbitTrap) {
        describe(*orbitTrap, "orbit_trap", openvdb::GRID_UNKNOWN, xform->copy());
        result.orbitTrap = orbitTrap;
    }
    if (options.buildDensity) {
        openvdb::FloatGrid::Ptr density = surface->deepCopy();
        openvdb::tools::sdfToFogVolume(*density);
        density->setName("density");
        density->setGridClass(openvdb::GRID_FOG_VOLUME);
        density->setCreator(std::string("hamilton ") + kVersion);
        result.density = density;
    }

    stats.activeVoxels = surface->activeVoxelCount();
    stats.leafCount = surface->tree().leafCount();
    stats.memoryBytes = surface->memUsage() + (result.density ? result.density->memUsage() : 0) +
                        (result.iterations ? result.iterations->memUsage() : 0) +
                        (result.orbitTrap ? result.orbitTrap->memUsage() : 0);
    return result;
}

} // namespace hamilton::fractal::detail
