#pragma once
/// \file classic_volume.h
/// The classic set at 128³ (FractalParams' defaults), built once per test binary, for
/// the tests of the march and the accelerator that need real bricks.

#include "core/params.h"
#include "fractal/volume.h"

#include <openvdb/openvdb.h>

namespace hamilton::render::testing {

constexpr double kClassicVoxel = 3.0 / 128.0; ///< world units

inline const fractal::Volume& classicVolume()
{
    static const fractal::Volume vol = [] {
        openvdb::initialize();
        VolumeParams volume;
        volume.voxelSize = kClassicVoxel;
        return fractal::buildVolume(FractalParams{}, volume);
    }();
    return vol;
}

} // namespace hamilton::render::testing
