// Assembling the volume's grids from the evaluated leaves (grid_assembly.h).
//
// The leaves go into one tree in the order of the waves, which depends only on the
// parameters, so the grid is identical for any number of threads. The interior
// tiles get their sign from a signed flood fill; `density` is the fog conversion
// of a copy of `surface`, and `iterations` shares its active topology.

#include "fractal/grid_assembly.h"

#include "hamilton/version.h"

#include <openvdb/tools/LevelSetUtil.h>
#include <openvdb/tools/SignedFloodFill.h>

#include <string>

namespace hamilton::fractal::detail {

namespace {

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
    for (LeafResult& r : leaves) {
        if (r.surface) surface->tree().addLeaf(r.surface.release());
        if (r.iterations && iterations) iterations->tree().addLeaf(r.iterations.release());
        r.iterations.reset();
    }
    // Interior tiles: the sign of every tile from its neighbours; leaf values keep
    // the signs the kernel computed (minLevel 1).
    openvdb::tools::signedFloodFill(surface->tree(), true, 1, 1);

    const openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(ctx.h);
    describe(*surface, "surface", openvdb::GRID_LEVEL_SET, xform);
    result.surface = surface;
    if (iterations) {
        describe(*iterations, "iterations", openvdb::GRID_UNKNOWN, xform->copy());
        result.iterations = iterations;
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
                        (result.iterations ? result.iterations->memUsage() : 0);
    return result;
}

} // namespace hamilton::fractal::detail
