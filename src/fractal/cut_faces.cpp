/// \file cut_faces.cpp
/// Where volume.bounds cuts the set (cutFaces, volume.h), and a box that would not.

#include "fractal/volume.h"

#include "core/quat.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace hamilton::fractal {

std::vector<std::string> cutFaces(const Volume& volume)
{
    std::vector<std::string> faces;
    if (!volume.surface) return faces;
    const openvdb::CoordBBox box = volume.indexBounds;
    const openvdb::FloatTree& tree = volume.surface->tree();
    // Inside where the value is below 0 (the mesher's inside): the voxels of the leaves and the tiles (interior
    // tiles hold −band) that lie on one of the box's six outermost layers.
    std::array<bool, 6> cut{};
    const auto mark = [&](const openvdb::CoordBBox& region) {
        const openvdb::Coord lo = region.min(), hi = region.max();
        for (int a = 0; a < 3; ++a) {
            if (lo[a] <= box.min()[a]) cut[std::size_t(2 * a)] = true;
            if (hi[a] >= box.max()[a]) cut[std::size_t(2 * a + 1)] = true;
        }
    };
    const auto onFace = [&](const openvdb::Coord& p) {
        for (int a = 0; a < 3; ++a)
            if (p[a] <= box.min()[a] || p[a] >= box.max()[a]) return true;
        return false;
    };
    for (auto leaf = tree.cbeginLeaf(); leaf; ++leaf) {
        const openvdb::CoordBBox b = leaf->getNodeBoundingBox();
        bool touches = false;
        for (int a = 0; a < 3; ++a) touches |= b.min()[a] <= box.min()[a] || b.max()[a] >= box.max()[a];
        if (!touches) continue;
        for (auto v = leaf->cbeginValueAll(); v; ++v) {
            const openvdb::Coord p = v.getCoord();
            if (*v < 0.0f && box.isInside(p) && onFace(p)) mark(openvdb::CoordBBox(p, p));
        }
    }
    // Tiles, active or not (interior tiles are inactive): the iterator stops above the
    // leaves, whose voxels were seen above.
    auto tiles = tree.cbeginValueAll();
    tiles.setMaxDepth(openvdb::FloatTree::ValueAllCIter::LEAF_DEPTH - 1);
    for (auto tile = tiles; tile; ++tile) {
        if (!(*tile < 0.0f)) continue;
        openvdb::CoordBBox b;
        tile.getBoundingBox(b);
        b.intersect(box);
        if (!b.empty()) mark(b);
    }
    const char* names[6] = {"x-", "x+", "y-", "y+", "z-", "z+"};
    for (std::size_t f = 0; f < 6; ++f)
        if (cut[f]) faces.emplace_back(names[f]);
    return faces;
}

std::pair<Vec3d, Vec3d> containingBounds(const FractalParams& fractal, const VolumeParams& volume)
{
    // An orbit with |z| > max(2, |c|) grows without bound (|z² + c| ≥ |z|² − |c| > |z|),
    // for z³ + c as well; so the set, in any 3D slice of 4D space, lies in that ball.
    const double exact = std::max(2.0, norm(fractal.c)) + fractal.epsilonFor(volume.voxelSize) + volume.voxelSize;
    const double r = std::ceil(exact * 20.0) / 20.0; // up to a twentieth: a number to type
    return {Vec3d(-r, -r, -r), Vec3d(r, r, r)};
}

} // namespace hamilton::fractal
