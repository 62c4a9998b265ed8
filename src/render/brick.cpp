#include "render/brick.h"

#include "util/check.h"

#include "util/memory.h"
#include "util/parallel.h"

#include <x86intrin.h>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace hamilton::render::detail {

namespace {

/// One 3³-cube dilation of an 8³ mask.
inline void dilate(std::uint64_t m[kBrickCells])
{
    std::uint64_t r[kBrickCells];
    for (int i = 0; i < kBrickCells; ++i) {
        std::uint64_t w = m[i];
        w |= ((w << 1) & 0xFEFEFEFEFEFEFEFEull) | ((w >> 1) & 0x7F7F7F7F7F7F7F7Full); // z
        w |= (w << 8) | (w >> 8);                                                     // y
        r[i] = w;
    }
    for (int i = 0; i < kBrickCells; ++i)                                             // x
        m[i] = r[i] | (i > 0 ? r[i - 1] : 0) | (i + 1 < kBrickCells ? r[i + 1] : 0);
}

/// The masks of a brick from its values' signs: `neg[i * 9 + j]` has bit k set when
/// value (i, j, k) ≤ 0.
inline void buildSkipMasks(const std::uint16_t* neg, SkipMasks* out)
{
    std::uint64_t m[kBrickCells];
    for (int i = 0; i < kBrickCells; ++i) {
        std::uint64_t w = 0;
        for (int j = 0; j < kBrickCells; ++j) {
            const unsigned rows = neg[i * kBrickDim + j] | neg[i * kBrickDim + j + 1] |
                                  neg[(i + 1) * kBrickDim + j] | neg[(i + 1) * kBrickDim + j + 1];
            w |= std::uint64_t((rows | (rows >> 1)) & 0xFFu) << (8 * j);
        }
        m[i] = w;
    }
    int level = 0;
    for (int d = 1; level < kSkipLevels; ++d) {
        dilate(m);
        if (d == kSkipCells[level]) {
            std::copy(m, m + kBrickCells, out->near[level]);
            ++level;
        }
    }
}

/// The least and greatest of n finite values (n a multiple of 16), four lanes at a
/// time in four independent pairs of accumulators: GCC does not vectorise a float
/// min/max reduction itself (NaN ordering), and a scalar loop is bound by its
/// dependency chain (it was 8 % of a 1920×1080 frame over 19 000 leaves).
inline void valueRange(const float* v, std::size_t n, float* lo, float* hi)
{
    __m128 mn[4], mx[4];
    for (int a = 0; a < 4; ++a) mn[a] = mx[a] = _mm_loadu_ps(v + 4 * a);
    for (std::size_t i = 16; i < n; i += 16)
        for (int a = 0; a < 4; ++a) {
            const __m128 x = _mm_loadu_ps(v + i + 4 * a);
            mn[a] = _mm_min_ps(mn[a], x);
            mx[a] = _mm_max_ps(mx[a], x);
        }
    const __m128 m = _mm_min_ps(_mm_min_ps(mn[0], mn[1]), _mm_min_ps(mn[2], mn[3]));
    const __m128 M = _mm_max_ps(_mm_max_ps(mx[0], mx[1]), _mm_max_ps(mx[2], mx[3]));
    alignas(16) float a[4], b[4];
    _mm_store_ps(a, m);
    _mm_store_ps(b, M);
    *lo = std::min(std::min(a[0], a[1]), std::min(a[2], a[3]));
    *hi = std::max(std::max(b[0], b[1]), std::max(b[2], b[3]));
}

/// The 2³ leaf blocks from `origin` (a leaf origin) in the tree behind `acc`.
LeafBlocks leafBlocksAt(Marcher::Accessor& acc, const openvdb::Coord& origin)
{
    LeafBlocks blocks;
    for (int n = 0; n < 8; ++n) {
        const openvdb::Coord q =
            origin.offsetBy((n >> 2) * kBrickCells, ((n >> 1) & 1) * kBrickCells, (n & 1) * kBrickCells);
        const Marcher::LeafType* leaf = acc.probeConstLeaf(q);
        blocks.leaf[n] = leaf ? leaf->buffer().data() : nullptr;
        blocks.tile[n] = leaf ? 0.0f : acc.getValue(q);
    }
    return blocks;
}

/// Fills the brick whose first value is at index `origin` (a leaf origin), and the
/// signs of its values: `neg[i * 9 + j]` gets bit k set when value (i, j, k) ≤ 0.
void fillBrick(Marcher::Accessor& acc, const openvdb::Coord& origin, float* out, std::uint16_t* neg)
{
    const LeafBlocks blocks = leafBlocksAt(acc, origin);
    float* o = out;
    for (int i = 0; i < kBrickDim; ++i)
        for (int j = 0; j < kBrickDim; ++j) {
            const int block = ((i >> 3) << 2) | ((j >> 3) << 1); // (a, b, 0); (a, b, 1) follows
            const float* row0 = blocks.leaf[block];
            const float* row1 = blocks.leaf[block + 1];
            const int base = ((i & 7) << 6) | ((j & 7) << 3);
            for (int k = 0; k < kBrickCells; ++k) o[k] = row0 ? row0[base + k] : blocks.tile[block];
            o[kBrickCells] = row1 ? row1[base] : blocks.tile[block + 1];
            unsigned bits = 0;
            for (int k = 0; k < kBrickDim; ++k) bits |= unsigned(o[k] <= 0.0f) << k;
            neg[i * kBrickDim + j] = std::uint16_t(bits);
            o += kBrickDim;
        }
}

/// For a brick whose first 8³ values (the block at `origin`) all have one sign:
/// true when one of its other values (the layers i = 8, j = 8 or k = 8, from the
/// neighbouring leaves or tiles) has the other sign: ≤ 0 when `negative`, else > 0.
/// So it tells whether such a brick holds both signs, reading 217 of its 729 values.
bool faceHasSign(Marcher::Accessor& acc, const openvdb::Coord& origin, bool negative)
{
    const auto opposite = [negative](float v) { return negative ? v <= 0.0f : v > 0.0f; };
    const LeafBlocks blocks = leafBlocksAt(acc, origin); // block 0, the block itself, unread
    for (int i = 0; i < kBrickDim; ++i)
        for (int j = 0; j < kBrickDim; ++j) {
            const int block = ((i >> 3) << 2) | ((j >> 3) << 1);
            const int base = ((i & 7) << 6) | ((j & 7) << 3);
            if (block > 0) {
                const float* row0 = blocks.leaf[block];
                if (row0) {
                    for (int k = 0; k < kBrickCells; ++k)
                        if (opposite(row0[base + k])) return true;
                } else if (opposite(blocks.tile[block])) {
                    return true;
                }
            }
            const float* row1 = blocks.leaf[block + 1];
            if (opposite(row1 ? row1[base] : blocks.tile[block + 1])) return true;
        }
    return false;
}

/// The origins of the bricks that may hold surface, sorted.
std::vector<openvdb::Coord> keptBricks(const openvdb::FloatTree& tree)
{
    // Candidate bricks: every leaf, and the leaf-sized blocks below it on −x/−y/−z
    // that are outside tiles (s > 0) when the leaf holds s ≤ 0: a crossing
    // between such a tile and the leaf's first layer lies in the cells of the
    // block below. (Interior tiles next to interior voxels hold no crossing.)
    std::vector<const Marcher::LeafType*> leaves;
    leaves.reserve(tree.leafCount());
    tree.getNodes(leaves); // the tree's order, as its leaf iterator (faster than it)
    std::vector<openvdb::Coord> candidates(leaves.size());
    std::vector<unsigned char> keep(leaves.size(), 0);
    tbb::enumerable_thread_specific<std::vector<openvdb::Coord>> extra;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves.size(), 64),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          Marcher::Accessor acc(tree);
                          auto& more = extra.local();
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                              const Marcher::LeafType& leaf = *leaves[i];
                              const openvdb::Coord o = leaf.origin();
                              candidates[i] = o;
                              const float* data = leaf.buffer().data();
                              float lo, hi;
                              valueRange(data, Marcher::LeafType::SIZE, &lo, &hi);
                              // Both signs in the leaf: keep without filling; else the
                              // crossing can only be in the last layer of cells.
                              keep[i] = (lo <= 0.0f && hi > 0.0f) || faceHasSign(acc, o, lo > 0.0f);
                              if (lo > 0.0f) continue;
                              for (int d = 1; d < 8; ++d) {
                                  const openvdb::Coord q = o.offsetBy(-(d & 1) * kBrickCells,
                                                                      -((d >> 1) & 1) * kBrickCells,
                                                                      -((d >> 2) & 1) * kBrickCells);
                                  if (!acc.probeConstLeaf(q) && acc.getValue(q) > 0.0f &&
                                      faceHasSign(acc, q, true))
                                      more.push_back(q);
                              }
                          }
                      });
    std::vector<openvdb::Coord> kept;
    for (std::size_t i = 0; i < candidates.size(); ++i)
        if (keep[i]) kept.push_back(candidates[i]);
    for (const auto& more : extra) kept.insert(kept.end(), more.begin(), more.end());
    std::sort(kept.begin(), kept.end()); // one order for any thread count
    kept.erase(std::unique(kept.begin(), kept.end()), kept.end());
    return kept;
}

} // namespace

void BrickSet::fillBox(unsigned primID, Marcher::Accessor& surface, Marcher::Accessor* iterations) const
{
    HAMILTON_CHECK(primID < boxes.size());
    std::atomic<std::uint8_t>& state = fill->state[primID];
    std::uint8_t expected = 0;
    if (!state.compare_exchange_strong(expected, 1, std::memory_order_acquire)) {
        // Another thread fills it (a few microseconds): wait until it is done.
        HAMILTON_CHECK(expected == 1 || expected == kFilled); // no other slot state exists
        while (state.load(std::memory_order_acquire) != kFilled) _mm_pause();
        return;
    }
    Box& b = boxes[primID];
    const openvdb::Coord origin(int(b.origin[0]), int(b.origin[1]), int(b.origin[2]));
    const std::uint32_t slot = fill->nextSlot.fetch_add(1, std::memory_order_relaxed);
    b.offset = slot * std::uint32_t(kBrickValues);
    // One slot per box: the slots handed out never outrun the boxes, nor the memory.
    HAMILTON_CHECK(slot < boxes.size());
    HAMILTON_CHECK((std::size_t(slot) + 1) * kBrickValues * sizeof(float) <= values.bytes());
    if (iterations) iterationBlocks[primID] = leafBlocksAt(*iterations, origin);
    std::uint16_t neg[kBrickDim * kBrickDim];
    fillBrick(surface, origin, static_cast<float*>(values.data()) + b.offset, neg);
    buildSkipMasks(neg, &skipMasks[primID]);
    state.store(kFilled, std::memory_order_release); // the brick, masks and offset above
}

BrickSet buildBricks(const openvdb::FloatGrid& surface, const openvdb::FloatGrid* iterations, LargeBuffer memory)
{
    const openvdb::FloatTree& tree = surface.tree();
    const std::vector<openvdb::Coord> kept = keptBricks(tree);
    BrickSet set;
    set.boxes.resize(kept.size());
    set.skipMasks.resize(kept.size());
    if (iterations) set.iterationBlocks.resize(kept.size());
    set.fill = std::make_unique<BrickSet::FillState>();
    set.fill->state.reset(new std::atomic<std::uint8_t>[kept.size()]);
    for (std::size_t i = 0; i < kept.size(); ++i) set.fill->state[i].store(0, std::memory_order_relaxed);
    // A slot for every box; prepare fills them as rays first enter the boxes, and
    // writes every value of a slot it hands out (pages never written cost nothing).
    const std::size_t bytes = kept.size() * sizeof(float) * kBrickValues;
    set.values = memory.bytes() >= bytes ? std::move(memory) : LargeBuffer(bytes + bytes / 4);
    const openvdb::math::Transform& xform = surface.transform();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, kept.size(), 1024),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                              Box& b = set.boxes[i];
                              b.offset = 0; // set when the brick is filled
                              const openvdb::Vec3d lo = xform.indexToWorld(kept[i].asVec3d());
                              const openvdb::Vec3d hi =
                                  xform.indexToWorld(kept[i].asVec3d() + openvdb::Vec3d(kBrickCells));
                              for (int a = 0; a < 3; ++a) {
                                  b.lo[a] = float(std::min(lo[a], hi[a]));
                                  b.hi[a] = float(std::max(lo[a], hi[a]));
                                  b.origin[a] = float(kept[i][a]);
                              }
                          }
                      });
    return set;
}

} // namespace hamilton::render::detail
