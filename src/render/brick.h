#pragma once
/// \file brick.h
/// The bricks under the accelerator's boxes (accelerator.h): for each leaf-sized block
/// of 8³ trilinear cells that can hold surface, a copy of its 9³ values, its world
/// bounds and its empty-space masks (brick.cpp), read by the march (brick_march.h)
/// and the hit record (hit.h). The boxes are found once per volume; a box's brick is
/// filled the first time a ray enters it (BrickSet::prepare). Internal to src/render.

#include "render/brick_layout.h"
#include "render/brick_march_lanes.h"
#include "render/marcher.h"
#include "util/memory.h"

#include <openvdb/openvdb.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

namespace hamilton::render::detail {

/// The 2³ leaf-sized blocks from a leaf origin (a brick's values span them): each
/// block's leaf buffer, or its tile's value where there is no leaf.
struct LeafBlocks {
    const float* leaf[8]; ///< block (a, b, c) at 4a + 2b + c; null for a tile
    float tile[8];        ///< the tile's value where leaf is null
};

/// Trilinear interpolation inside a brick at brick-local index coordinates in
/// [0, 8]³. The marcher only asks for points of the ray clipped to the box, so up to
/// rounding (a coordinate of −1e-6 or 8 + 1e-6: truncation and the min keep the cell
/// in range, and the weight is off by the same 1e-6).
__attribute__((always_inline)) inline float brickSample(const float* b, float x, float y, float z)
{
    return sampleBrick1(b, x, y, z);
}

/// The boxes of a volume with their bricks, masks and iteration blocks, index for index.
///
/// A box's brick, masks and iteration blocks are filled the first time a ray enters
/// the box (prepare), not with the boxes: a frame's rays enter about a third of them,
/// and the fill of the others and the first touch of their memory were most of the
/// scene's set-up (counts and times in docs/DESIGN.md §6). The first thread to enter a box fills it
/// into the next free slot of `values`, the others wait for it; the values are the
/// box's whatever the slot, so the pixels do not depend on the order (or on the
/// thread count), only where in memory a brick lies does.
struct BrickSet {
    /// The boxes' bounds and origins (all set by buildBricks); `offset` once filled.
    mutable std::vector<Box> boxes;
    /// kBrickValues floats per slot, one slot per box (uninitialised until filled,
    /// slots handed out in the order boxes are first entered); may be larger
    /// (memory handed on from an earlier scene, buildBricks).
    LargeBuffer values;
    mutable std::vector<SkipMasks> skipMasks;           ///< per box, once filled
    /// Per box when built with an `iterations` grid (else empty), once filled: its
    /// leaves (or tile values) of the 2³ leaf blocks from the box's origin, so that
    /// the color look-up at a hit needs no tree walk.
    mutable std::vector<LeafBlocks> iterationBlocks;
    /// Per box: 0 empty, 1 being filled, 2 filled (prepare); and the next free slot.
    struct FillState {
        std::unique_ptr<std::atomic<std::uint8_t>[]> state;
        std::atomic<std::uint32_t> nextSlot{0};
    };
    std::unique_ptr<FillState> fill;

    /// Makes sure box `primID` is filled before a ray marches it: its values, masks
    /// and (when `iterations` is not null) iteration blocks, read through `surface`
    /// and `iterations`, accessors of the grids the set was built from. Safe from
    /// any number of threads at once.
    void prepare(unsigned primID, Marcher::Accessor& surface, Marcher::Accessor* iterations) const
    {
        if (fill->state[primID].load(std::memory_order_acquire) != kFilled) fillBox(primID, surface, iterations);
    }
    /// The boxes filled so far.
    std::size_t filledCount() const { return fill->nextSlot.load(std::memory_order_relaxed); }

    /// The values of box `b`'s brick (prepared).
    const float* brick(const Box& b) const { return static_cast<const float*>(values.data()) + b.offset; }

private:
    static constexpr std::uint8_t kFilled = 2;
    void fillBox(unsigned primID, Marcher::Accessor& surface, Marcher::Accessor* iterations) const;
};

/// The boxes over `surface` (sorted by origin: one order for any thread count), to be
/// filled (BrickSet::prepare) from `surface` and, when `iterations` is not null, its
/// iteration blocks from it; both grids must outlive the set. Candidate bricks: every
/// leaf, and the leaf-sized blocks below it on −x/−y/−z that are outside tiles
/// (s > 0) when the leaf holds s ≤ 0; kept are those whose 9³ values hold both signs.
/// The values go into `memory` when it is large enough (an earlier scene's, already
/// faulted in: 3 % of a 1280×720 sweep frame's CPU was the kernel zeroing 30 MB of
/// new bricks), else into a new block with a quarter more room than they need (a
/// later volume may need more; pages that are never written cost nothing).
BrickSet buildBricks(const openvdb::FloatGrid& surface, const openvdb::FloatGrid* iterations,
                     LargeBuffer memory = {});

} // namespace hamilton::render::detail
