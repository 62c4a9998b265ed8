#pragma once
/// \file surface_following.h
/// Internal to the volume builder: pass 2, which evaluates the candidate leaves
/// reachable from outside in waves and skips the interior (surface_following.cpp).

#include "fractal/build_context.h"
#include "fractal/leaf_evaluation.h"

#include <vector>

namespace hamilton::fractal::detail {

/// Evaluates, wave by wave (each TBB-parallel), the candidates of `lattice` that the
/// surface following reaches from its seeds (every candidate when ctx.dense), and
/// marks them Visited; the candidates left are enclosed by wholly inside leaves.
/// Returns every evaluated leaf in wave order, which depends only on the
/// parameters, never on the number of threads.
std::vector<LeafResult> followSurface(const BuildContext& ctx, LeafLattice& lattice);

} // namespace hamilton::fractal::detail
