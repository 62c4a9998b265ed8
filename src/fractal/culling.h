#pragma once
/// \file culling.h
/// Internal to the volume builder: the culling bound that proves a block of voxels
/// outside the band (its derivation is in culling.cpp), and pass 1 of the build,
/// which classifies the leaves of the lattice with it.

#include "fractal/build_context.h"

#include <cmath>
#include <vector>

namespace hamilton::fractal::detail {

inline constexpr double kLipschitzSafety = 2.0; ///< L of the culling bound (culling.cpp)
inline constexpr double kKnSafety = 1.0;        ///< L of the distance-to-K_N condition (culling.cpp)

/// The test of culling.cpp on a block's bound: every voxel escapes (no point of
/// K_N within L_K r) and every d is above the band. A non-finite value (an orbit
/// through 0) gives no information. `halfDiagonal`: world units.
inline bool boundIsOutside(const BuildContext& ctx, double v, double toKN, double halfDiagonal)
{
    if (!std::isfinite(v) || !std::isfinite(toKN)) return false;
    return toKN >= kKnSafety * halfDiagonal && v - ctx.epsilon >= ctx.band + kLipschitzSafety * halfDiagonal;
}

/// Pass 1, TBB-parallel over 32³ blocks: marks the leaves of `lattice` that the
/// bound does not prove outside as Candidate, or Seed when their centre lies
/// outside the set. Returns the counters of each block, in lattice order.
std::vector<TaskStats> markCandidates(const BuildContext& ctx, LeafLattice& lattice);

} // namespace hamilton::fractal::detail
