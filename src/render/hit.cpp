#include "render/hit.h"

#include <cmath>

namespace hamilton::render::detail {

namespace {

/// The trilinear `iterations` value at an index-space point of box `primID`: from
/// the box's leaf when the cell's eight corners lie in it (the arithmetic of
/// Marcher::trilinearOf, so the same value), else through the tree.
float iterationsAt(const BrickSet& bricks, Marcher::Accessor& iterAcc, unsigned primID, const Vec3f& index)
{
    const float fx = std::floor(index.x), fy = std::floor(index.y), fz = std::floor(index.z);
    const Box& box = bricks.boxes[primID];
    const int i = int(fx) - int(box.origin[0]), j = int(fy) - int(box.origin[1]),
              k = int(fz) - int(box.origin[2]);
    if (unsigned(i) >= unsigned(kBrickCells) || unsigned(j) >= unsigned(kBrickCells) ||
        unsigned(k) >= unsigned(kBrickCells))
        return Marcher::trilinearOf(iterAcc, index.x, index.y, index.z);
    const LeafBlocks& blocks = bricks.iterationBlocks[primID];
    float c[8];
    for (int n = 0; n < 8; ++n) {
        const int x = i + (n >> 2), y = j + ((n >> 1) & 1), z = k + (n & 1);
        const int block = ((x >> 3) << 2) | ((y >> 3) << 1) | (z >> 3);
        const float* leaf = blocks.leaf[block];
        c[n] = leaf ? leaf[((x & 7) << 6) | ((y & 7) << 3) | (z & 7)] : blocks.tile[block];
    }
    return Marcher::lerpCorners(c, index.x - fx, index.y - fy, index.z - fz);
}

} // namespace

void finishHit(const BrickSet& bricks, const Marcher& marcher, Marcher::Accessor& acc, Marcher::Accessor* iterAcc,
               const Ray& ray, float t, unsigned primID, Hit* hit)
{
    hit->t = t;
    hit->position = ray.at(hit->t);
    const Vec3f index = marcher.indexFromWorld(hit->position);
    const Box& box = bricks.boxes[primID];
    const Vec3f local = index - Vec3f(box.origin[0], box.origin[1], box.origin[2]);
    // Central differences (±½ voxel) of the trilinear field: each sample from the
    // brick when it lies in the brick's cells, else through the tree (near a face
    // of the brick, one sample of a pair at most).
    const float* b = bricks.brick(box);
    const auto sample = [&](float dx, float dy, float dz) {
        const float x = local.x + dx, y = local.y + dy, z = local.z + dz;
        constexpr float top = float(kBrickCells);
        if (x >= 0.0f && y >= 0.0f && z >= 0.0f && x <= top && y <= top && z <= top)
            return brickSample(b, x, y, z);
        return marcher.sample(acc, Vec3f(index.x + dx, index.y + dy, index.z + dz));
    };
    const Vec3f g(sample(0.5f, 0, 0) - sample(-0.5f, 0, 0), sample(0, 0.5f, 0) - sample(0, -0.5f, 0),
                  sample(0, 0, 0.5f) - sample(0, 0, -0.5f));
    const float len = length(g);
    hit->normal = len > 0.0f ? g / len : -ray.direction;
    hit->iterations = iterAcc ? iterationsAt(bricks, *iterAcc, primID, index) : 0.0f;
}

} // namespace hamilton::render::detail
