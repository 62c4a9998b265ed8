#pragma once
/// \file sphere_volume.h
/// An analytic test object for the renderer tests: a level-set sphere built by
/// OpenVDB itself (tools::createLevelSetSphere), wrapped as a Hamilton volume.

#include "fractal/volume.h"

#include <openvdb/tools/LevelSetSphere.h>

namespace hamilton::render::testing {

/// A sphere of `radius` (world units) at `centre`, voxel size `voxel`, band ±3 voxels.
inline fractal::Volume sphereVolume(double radius, openvdb::Vec3f centre, double voxel)
{
    openvdb::initialize();
    fractal::Volume v;
    v.surface = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(float(radius), centre,
                                                                        float(voxel), 3.0f);
    v.voxelSize = voxel;
    return v;
}

} // namespace hamilton::render::testing
