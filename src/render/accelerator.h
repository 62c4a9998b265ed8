#pragma once
/// \file accelerator.h
/// The volume path's Tracer: an Embree scene of user-geometry boxes over the leaves
/// of the `surface` level set, with the marcher (marcher.h) as the boxes' intersect
/// and occluded callbacks. Internal to src/render (it includes OpenVDB; Embree stays
/// inside accelerator.cpp).
///
/// One box per leaf-sized block of 8³ trilinear cells (from a leaf's first voxel
/// centre to the next leaf's) whose 9³ corner values hold both signs: the cells that
/// can hold surface. Blocks of one sign (the outer band, interior leaves) get no box,
/// and neither do active tiles (one value: no crossing inside; crossings at their
/// faces lie in the blocks of the neighbouring leaves, which are candidates too).
/// Each box keeps a copy of its 9³ values (a brick, 2.9 KB), so marching inside a
/// box reads one contiguous array and never the tree, and three 8³ bit masks of the
/// cells near a cell with a corner ≤ 0 (within 1, 2, 4 cells), so the march steps
/// over cells that cannot hold the surface without sampling them.
///
/// Embree's BVH traversal finds the boxes a ray enters, nearest first as far as its
/// BVH order allows; the callback clips the ray to the box, marches from the box's
/// entry to its exit, and on a hit shrinks ray.tfar, so farther boxes are culled and
/// the nearest hit wins whatever the order. Shadow and ambient-occlusion rays go
/// through rtcOccluded1 (or rtcOccluded8 for the shadow rays of a packet of primary
/// rays) and the same marcher.
///
/// The parts: brick.h builds the boxes and their bricks, brick_march.h marches
/// inside one box, hit.h makes the hit record, and accelerator.cpp is the Embree
/// glue (scene, callbacks, packets).

#include "render/marcher.h"
#include "render/ray.h"
#include "util/memory.h"

#include <openvdb/openvdb.h>

#include <memory>

namespace hamilton::render {

class Accelerator final : public Tracer {
public:
    /// Builds the Embree scene over `surface` (a level set with a uniform linear
    /// transform). `iterations` (may be null) is sampled at hits for iterations.Y.
    /// The grids must outlive the accelerator. The scene is committed inside
    /// tbb::this_task_arena::isolate (Embree can crash when a commit joins nested
    /// TBB work). The bricks go into `brickMemory` when it is large enough (an
    /// earlier scene's, takeBrickMemory).
    Accelerator(openvdb::FloatGrid::ConstPtr surface, openvdb::FloatGrid::ConstPtr iterations,
                LargeBuffer brickMemory = {});
    ~Accelerator() override;

    Context* newContext() const override;
    bool intersect(Context&, const Ray&, float tMin, float tMax, Hit* hit) const override;
    bool isOccluded(Context&, const Ray&, float tMin, float tMax) const override;
    bool isInside(Context&, const Vec3f& p) const override;
    /// intersect for `count` ≤ 8 rays at once over [0, tMax] (one Embree packet, for
    /// coherent primary rays): the same hits, bitwise, as intersect on each ray.
    void intersect8(Context&, const Ray* rays, int count, float tMax, Hit* hits, bool* found) const;
    /// isOccluded for `count` ≤ 8 rays at once, ray i over [0, tMax[i]] (one Embree
    /// packet, e.g. the shadow rays of neighbouring pixels towards one light): the
    /// same answers as isOccluded on each ray (any box with a crossing occludes,
    /// whatever the order Embree visits them in).
    void occluded8(Context&, const Ray* rays, const float* tMax, int count, bool* occluded) const;
    float voxelSize() const override;
    /// The boxes whose bricks are filled so far: a box's brick is filled when a ray
    /// first enters it (render/brick.h), so a frame that sees part of the volume
    /// fills part of them.
    std::size_t filledBoxCount() const;
    /// The memory of the bricks, for the next scene; this scene cannot trace after it.
    LargeBuffer takeBrickMemory();

    /// Boxes in the Embree scene.
    std::size_t boxCount() const;
    /// True when built over exactly these grid objects.
    bool isOver(const openvdb::FloatGrid::ConstPtr& surface, const openvdb::FloatGrid::ConstPtr& iterations) const;

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

} // namespace hamilton::render
