#pragma once
/// \file leaf_evaluation.h
/// Internal to the volume builder: evaluating one 8³ leaf of the lattice, the unit
/// of work of the surface following (surface_following.h).

#include "fractal/build_context.h"
#include "util/parallel.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace hamilton::fractal::detail {

/// What evaluating one leaf gave.
struct LeafResult {
    std::unique_ptr<LeafT> surface;    ///< null when no voxel is active
    std::unique_ptr<LeafT> iterations; ///< null when no voxel is active or !ctx.buildIterations
    std::unique_ptr<LeafT> orbitTrap;  ///< null when no voxel is active or !ctx.buildOrbitTrap
    uint32_t neighbours = 0;     ///< bit 9(dx+1) + 3(dy+1) + (dz+1): continue into that neighbour
    openvdb::Coord origin;       ///< index-space origin of the leaf
    /// No active voxel, every voxel at or below −band, and the leaf wholly in the
    /// box: an interior tile (grid_assembly.cpp).
    bool wholeInside = false;
    TaskStats stats;
};

/// The values of `iterations` and `orbit_trap` where the surface crosses the lattice,
/// from which the volume's value ranges are taken (grid_assembly.cpp): at every
/// crossing of s = 0 along an edge between two active voxels of one leaf, the value
/// interpolated linearly to the crossing (what a hit there interpolates; edges across
/// leaves are left out); non-finite values are left out. Each thread appends those of
/// the leaves it evaluates while their values are in its cache; the order of the
/// whole depends on the threads, its multiset of values does not (nor, therefore, a
/// percentile of it).
struct SurfaceSamples {
    tbb::enumerable_thread_specific<std::vector<float>> iterations;
    tbb::enumerable_thread_specific<std::vector<float>> orbitTrap;
};

/// Every thread's values of one kind in one vector.
std::vector<float> gatherSamples(tbb::enumerable_thread_specific<std::vector<float>>& perThread);

/// Evaluates the leaf at `origin` (index space; its eight 4³ sub-blocks, each first
/// tested with the culling bound). Throws ResourceError when the leaf would exceed
/// ctx.leafLimit. Appends the leaf's crossings to ctx.samples (when not null) for
/// the grids it builds. Thread-safe (one scratch leaf per thread).
LeafResult evaluateLeaf(const BuildContext& ctx, const openvdb::Coord& origin);

} // namespace hamilton::fractal::detail
