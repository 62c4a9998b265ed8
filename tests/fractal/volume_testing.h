#pragma once
/// \file volume_testing.h
/// Helpers shared by the volume-builder tests.

#include "core/params.h"
#include "fractal/volume.h"

namespace hamilton::fractal::testing {

/// The cube [−half, half]³ sampled by `voxels` voxels across.
inline VolumeParams cube(int voxels, double half = 1.5)
{
    VolumeParams v;
    v.boundsMin = {-half, -half, -half};
    v.boundsMax = {half, half, half};
    v.voxelSize = 2 * half / voxels;
    return v;
}

/// Distance from the origin (world units) at which `surface` first changes sign from
/// negative to non-negative along the half axis (axis, sign), by linear interpolation
/// between consecutive voxel centres (what trilinear sampling gives on an axis);
/// −1 when no crossing lies within `maxVoxels`.
inline double axisZeroCrossing(const Volume& vol, int axis, int sign, int maxVoxels = 63)
{
    auto acc = vol.surface->getConstAccessor();
    for (int i = 0; i < maxVoxels; ++i) {
        openvdb::Coord a(0, 0, 0), b(0, 0, 0);
        a[axis] = sign * i;
        b[axis] = sign * (i + 1);
        const double sa = acc.getValue(a), sb = acc.getValue(b);
        if (sa < 0 && sb >= 0) return (i + sa / (sa - sb)) * vol.voxelSize;
    }
    return -1;
}

/// The active voxels of `dense` (a dense build) that `culled` lacks or holds with
/// another value; *active gets how many active voxels `dense` has.
inline size_t culledMismatches(const Volume& culled, const Volume& dense, size_t* active)
{
    size_t n = 0, bad = 0;
    auto acc = culled.surface->getConstAccessor();
    for (auto it = dense.surface->cbeginValueOn(); it; ++it, ++n) {
        float x;
        if (!acc.probeValue(it.getCoord(), x) || x != *it) ++bad;
    }
    *active = n;
    return bad;
}

} // namespace hamilton::fractal::testing
