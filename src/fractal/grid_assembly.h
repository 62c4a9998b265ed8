#pragma once
/// \file grid_assembly.h
/// Internal to the volume builder: the last step, from the evaluated leaves to the
/// three grids of a Volume (grid_assembly.cpp).

#include "fractal/build_context.h"
#include "fractal/leaf_evaluation.h"
#include "fractal/volume.h"

#include <vector>

namespace hamilton::fractal::detail {

/// The Volume of a build: `surface` from `leaves` (taken, in their order) with its
/// interior tiles (the leaves known to be inside), `iterations` and `density` as `options` asks, names,
/// classes, transform and creator, and the stats of `blockStats`, `leaves` and
/// `lattice` (estimatedBytes and seconds are left to the caller).
Volume assembleVolume(const BuildContext& ctx, const BuildOptions& options, const LeafLattice& lattice,
                      const std::vector<TaskStats>& blockStats, std::vector<LeafResult>& leaves);

} // namespace hamilton::fractal::detail
