#pragma once
/// \file brick_layout.h
/// The layout of a brick and of its skip masks (brick.h), apart from brick.h's
/// OpenVDB types so that the brick march (brick_march_lanes.h) can be compiled per
/// instruction set without OpenVDB. Internal to src/render.

#include <cstdint>

namespace hamilton::render::detail {

/// A brick: the (8 + 1)³ voxel values from a leaf's origin to the next leaf's first
/// voxels, so the trilinear field over the leaf's 8³ cells needs no tree look-ups.
constexpr int kBrickCells = 8;                 ///< cells per axis (one leaf)
constexpr int kBrickDim = kBrickCells + 1;     ///< values per axis
constexpr int kBrickValues = kBrickDim * kBrickDim * kBrickDim;

/// One box of the scene: the cells of one brick, in world bounds (float), with the
/// index-space position of its first value and its values' offset in BrickSet::values.
struct Box {
    float lo[3];
    float hi[3];
    float origin[3];
    std::uint32_t offset;
};

/// Empty-space masks of a brick: 8³ bits (word i = cell row x, bit 8·y + z), one per
/// skip distance. A cell is "solid" when one of its 8 corner values is ≤ 0 (only such
/// cells can hold a point with s ≤ 0: trilinear values are convex combinations of the
/// corners). near[m] holds the cells within chessboard distance kSkipCells[m] of a
/// solid cell (the solid set dilated by that many 3³ cubes); from a point in a cell
/// outside near[m], every point within kSkipCells[m] cells (max norm) is outside any
/// solid cell, so the march may step that far (clipped to the box) without sampling.
constexpr int kSkipLevels = 3;
constexpr int kSkipCells[kSkipLevels] = {1, 2, 4};
struct SkipMasks {
    std::uint64_t near[kSkipLevels][kBrickCells];
};

} // namespace hamilton::render::detail
