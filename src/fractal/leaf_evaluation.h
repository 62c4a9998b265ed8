#pragma once
/// \file leaf_evaluation.h
/// Internal to the volume builder: evaluating one 8³ leaf of the lattice, the unit
/// of work of the surface following (surface_following.h).

#include "fractal/build_context.h"

#include <cstdint>
#include <memory>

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

/// Evaluates the leaf at `origin` (index space; its eight 4³ sub-blocks, each first
/// tested with the culling bound). Throws ResourceError when the leaf would exceed
/// ctx.leafLimit. Thread-safe (one scratch leaf per thread).
LeafResult evaluateLeaf(const BuildContext& ctx, const openvdb::Coord& origin);

} // namespace hamilton::fractal::detail
