#pragma once
/// \file memory_guard.h
/// Internal to the volume builder: the memory guard, before the build (an estimate
/// against the limit) and during it (a leaf budget); see memory_guard.cpp.

#include "core/params.h"
#include "fractal/volume.h"

#include <cstddef>

namespace hamilton::fractal::detail {

/// The guard before a build: returns estimateVolumeBytes, or throws ResourceError
/// naming the estimate and `limitBytes` when the estimate is above it.
size_t checkMemoryEstimate(const FractalParams& fractal, const VolumeParams& volume, size_t limitBytes);

/// The guard while building: how many leaves of `surface` fit in `limitBytes` with
/// the grids `options` builds (no limit when !options.checkMemory).
size_t leafBudget(size_t limitBytes, const BuildOptions& options);

} // namespace hamilton::fractal::detail
