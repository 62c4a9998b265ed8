#include "render/marcher.h"

#include "util/error.h"

#include <algorithm>
#include <cmath>

namespace hamilton::render {

Marcher::Marcher(const GridType& surface) : mGrid(&surface)
{
    const openvdb::math::Transform& xform = surface.transform();
    if (!xform.isLinear() || !xform.hasUniformScale())
        throw ValueError("render: the surface grid '" + surface.getName() +
                         "' needs a uniform linear transform");
    const openvdb::Vec3d o = xform.indexToWorld(openvdb::Vec3d(0, 0, 0));
    mOrigin = Vec3f(float(o.x()), float(o.y()), float(o.z()));
    mVoxelSize = float(xform.voxelSize()[0]);
    mInvVoxel = 1.0f / mVoxelSize;
}

} // namespace hamilton::render
