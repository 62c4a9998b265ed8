/// \file vdb_write.cpp
/// writeVdbGrids (vdb_write.h): OpenVDB's file layout, written on every core.
///
/// io::File::write took longer than the build itself. Where its time went (perf of
/// `hamilton volume` at 512³, docs/DESIGN.md §3.9):
/// - system calls: libstdc++'s filebuf hands every write of 1 KiB or more straight
///   to the kernel, and OpenVDB writes each leaf's Blosc block (about 2 KB) with its
///   own os.write: one system call per leaf;
/// - serialising the leaves on one thread: the active-mask selection, Blosc (LZ4 at
///   level 9 with shuffle; LZ4 clears its 16 KiB state on every call, and Blosc
///   splits a block of 4-byte values into 4 streams: 4 calls per leaf) and a few
///   allocations per block.
/// So the file goes through our own stream buffer (FileBuffer: 4 MiB, pwrite, seeks
/// for the grid offsets OpenVDB patches in), and each grid's leaf buffers are
/// serialised in parallel: Grid::writeBuffers writes the leaves' own writeBuffers in
/// tree order and nothing else (RootNode → InternalNode → LeafNode, buffers only at
/// the leaves), so chunks of consecutive leaves can be written into memory streams
/// that carry the file stream's I/O state (compression flags, background, half
/// flag: OpenVDB keeps them in the stream's iword/pword slots, which copyfmt
/// copies) and appended in order. The result is OpenVDB's own bytes, header and
/// offsets included, because the rest of the file is written by io::Archive::write
/// or, without Blosc or zip, by its own steps taken one by one (StreamArchive; see
/// the third pass below); vdb_write_test compares the file with io::File's.
/// Chunks go in waves of 4 per thread, and while one wave is written to the file
/// (on the calling thread: the copy into the page cache is sequential) the next is
/// serialised by the other threads into a second set of buffers; both sets are
/// reused across waves, so the extra memory is a few MiB, touched once. A chunk
/// goes to pwrite as it is, not through the stream buffer's copy. Without Blosc or
/// zip (writeVdb's files) a leaf is serialised by appendLeaf instead of its own
/// writeBuffers: the same bytes without the stream calls and heap blocks of each
/// leaf. And io::Archive's file_bbox_min/max, which OpenVDB finds by visiting the
/// active voxels of each leaf not yet inside the box so far, on one thread, come
/// from the leaves' mask words in parallel
/// (ParallelWriteGrid::evalActiveVoxelBoundingBox).
/// Third pass (issue 29, perf at 1024³): OpenVDB's Archive::writeGrid walks every
/// inactive voxel of every leaf once more for the file_delayed_load metadata (the
/// MaskCompress byte of each leaf; 12 % of the write's samples), and math::half's
/// software conversion and the per-voxel loops of the gather were most of the rest
/// of the serialising. So without Blosc or zip StreamArchive takes writeGrid's steps
/// itself, with that metadata from one parallel walk per grid (leaf list, encodeLeaf,
/// boxes) that the buffers reuse; inactive voxels are compared 64 at a time (AVX),
/// active values gathered by AVX-512 compress, and half floats converted by F16C
/// (floatsToHalf: Imath's bits exactly, NaN groups by Imath). The codec is the caller's
/// (`compression`); writeVdb asks for the active mask alone since issue 29: Blosc
/// (OpenVDB's fixed LZ4 call, which clears its 16 KiB state on every call, four
/// calls per leaf) cost two thirds of the write for a quarter of the bytes
/// (vdb_io.cpp). Its BLOSC_NEVER_SPLIT mode would make it one call per leaf, but
/// its blocks carry a flag that only newer Blosc decoders read, so it is not used.

#include "fractal/vdb_write.h"

#include "util/cpu.h"
#include "util/error.h"
#include "util/parallel.h"

#include <openvdb/io/Archive.h>
#include <openvdb/io/Compression.h>
#include <openvdb/io/DelayedLoadMetadata.h>
#include <openvdb/io/GridDescriptor.h>

#include <fcntl.h>
#include <immintrin.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <map>
#include <memory>
#include <set>
#include <ostream>
#include <streambuf>

namespace hamilton::fractal::detail {

namespace {

/// An output stream buffer on a file descriptor: a large buffer, pwrite at the
/// logical position, and seeks (OpenVDB seeks back to patch each grid's offsets).
/// A failed write is remembered (error()) and fails the stream.
class FileBuffer final : public std::streambuf {
public:
    explicit FileBuffer(const std::string& path) : mBuffer(kBytes)
    {
        mFd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
        if (mFd < 0) throw IoError(std::strerror(errno));
        setp(mBuffer.data(), mBuffer.data() + mBuffer.size());
    }
    ~FileBuffer() override
    {
        if (mFd >= 0) ::close(mFd);
    }
    FileBuffer(const FileBuffer&) = delete;
    FileBuffer& operator=(const FileBuffer&) = delete;

    /// Flushes and closes; false (and error() set) when a write or the close failed.
    bool close()
    {
        const bool flushed = flush();
        if (::close(mFd) != 0 && !mError) mError = errno;
        mFd = -1;
        return flushed && !mError;
    }
    /// The errno of the first failed write or close, 0 if none.
    int error() const { return mError; }

protected:
    int_type overflow(int_type c) override
    {
        if (!flush()) return traits_type::eof();
        if (!traits_type::eq_int_type(c, traits_type::eof())) {
            *pptr() = traits_type::to_char_type(c);
            pbump(1);
        }
        return traits_type::not_eof(c);
    }

    std::streamsize xsputn(const char* s, std::streamsize n) override
    {
        if (size_t(n) >= kDirectBytes) { // a chunk of leaves: straight to the file, not copied
            if (!flush() || !writeAt(s, size_t(n))) return 0;
            return n;
        }
        if (n > epptr() - pptr() && !flush()) return 0;
        std::memcpy(pptr(), s, size_t(n));
        pbump(int(n));
        return n;
    }

    int sync() override { return flush() ? 0 : -1; }

    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode which) override
    {
        if (!(which & std::ios_base::out)) return pos_type(off_type(-1));
        if (dir == std::ios_base::cur && off == 0) return pos_type(mPos + (pptr() - pbase())); // tellp
        if (!flush()) return pos_type(off_type(-1));
        const off_type target = dir == std::ios_base::beg ? off : dir == std::ios_base::cur ? mPos + off : mEnd + off;
        if (target < 0) return pos_type(off_type(-1));
        mPos = target;
        return pos_type(target);
    }

    pos_type seekpos(pos_type p, std::ios_base::openmode which) override
    {
        return seekoff(off_type(p), std::ios_base::beg, which);
    }

private:
    static constexpr size_t kBytes = size_t(4) << 20;
    static constexpr size_t kDirectBytes = size_t(64) << 10; ///< written without the copy

    bool flush()
    {
        const size_t n = size_t(pptr() - pbase());
        setp(mBuffer.data(), mBuffer.data() + mBuffer.size());
        return n == 0 || writeAt(mBuffer.data(), n);
    }

    bool writeAt(const char* s, size_t n)
    {
        if (mError) return false;
        while (n > 0) {
            const ssize_t w = ::pwrite(mFd, s, n, off_t(mPos));
            if (w < 0 && errno == EINTR) continue;
            if (w <= 0) {
                mError = w < 0 ? errno : ENOSPC;
                return false;
            }
            s += w;
            n -= size_t(w);
            mPos += off_type(w);
        }
        mEnd = std::max(mEnd, mPos);
        return true;
    }

    std::vector<char> mBuffer;
    int mFd = -1;
    int mError = 0;
    off_type mPos = 0; ///< file offset of pbase()
    off_type mEnd = 0; ///< file size so far
};

/// Bytes appended to a block that grows by doubling and is kept across clear(): what a
/// chunk's leaves are serialised into. extend(n) hands out the next n bytes as they
/// are (std::vector's resize zero-filled every value before it was copied over).
class ByteBuffer {
public:
    void clear() { mSize = 0; }
    const char* data() const { return mData.get(); }
    size_t size() const { return mSize; }
    /// The next `n` bytes, uninitialised, now part of size().
    char* extend(size_t n)
    {
        if (mSize + n > mCapacity) grow(mSize + n);
        char* at = mData.get() + mSize;
        mSize += n;
        return at;
    }

private:
    void grow(size_t need)
    {
        const size_t capacity = std::max(need, std::max(mCapacity * 2, size_t(64) << 10));
        std::unique_ptr<char[]> bigger(new char[capacity]);
        if (mSize) std::memcpy(bigger.get(), mData.get(), mSize);
        mData = std::move(bigger);
        mCapacity = capacity;
    }

    std::unique_ptr<char[]> mData;
    size_t mSize = 0, mCapacity = 0;
};

/// An output stream buffer on a ByteBuffer (the leaves' own writeBuffers write to it).
class MemoryBuffer final : public std::streambuf {
public:
    void clear() { mBytes.clear(); }
    const char* data() const { return mBytes.data(); }
    size_t size() const { return mBytes.size(); }
    ByteBuffer& bytes() { return mBytes; } ///< to append to without the stream

protected:
    int_type overflow(int_type c) override
    {
        if (!traits_type::eq_int_type(c, traits_type::eof())) *mBytes.extend(1) = traits_type::to_char_type(c);
        return traits_type::not_eof(c);
    }
    std::streamsize xsputn(const char* s, std::streamsize n) override
    {
        if (n > 0) std::memcpy(mBytes.extend(size_t(n)), s, size_t(n));
        return n;
    }

private:
    ByteBuffer mBytes;
};

using Leaf = openvdb::FloatTree::LeafNodeType;
using LeafMask = Leaf::NodeMaskType;

/// Appends `n` bytes at `p` to `out`.
void append(ByteBuffer& out, const void* p, size_t n) { std::memcpy(out.extend(n), p, n); }

/// Appends the words of `mask` (NodeMask::save).
void appendMask(ByteBuffer& out, const LeafMask& mask)
{
    LeafMask::Word words[LeafMask::WORD_COUNT];
    for (openvdb::Index w = 0; w < LeafMask::WORD_COUNT; ++w) words[w] = mask.getWord<LeafMask::Word>(w);
    append(out, words, sizeof words);
}

/// Appends `count` floats, as floats or as OpenVDB's half floats (io::HalfWriter:
/// math::half's bits, which floatsToHalf gives, converted straight into the buffer).
void appendValues(ByteBuffer& out, const float* values, size_t count, bool toHalf)
{
    if (!toHalf) {
        append(out, values, count * sizeof(float));
        return;
    }
    uint16_t bits[Leaf::SIZE];
    floatsToHalf(values, bits, count);
    append(out, bits, count * sizeof(uint16_t));
}

std::atomic<bool> gSimd{true}; ///< setSimdForTesting

/// The CPU's features, or none while a test has turned them off.
const util::CpuFeatures& cpu()
{
    static const util::CpuFeatures none;
    return gSimd.load(std::memory_order_relaxed) ? util::cpuFeatures() : none;
}

/// Bit i set where values[i] == v (i < 64; a NaN equals nothing, -0 equals +0, as ==).
__attribute__((target("avx"))) uint64_t equalMaskAvx(const float* values, float v)
{
    const __m256 u = _mm256_set1_ps(v);
    uint64_t m = 0;
    for (int k = 0; k < 8; ++k)
        m |= uint64_t(unsigned(_mm256_movemask_ps(_mm256_cmp_ps(_mm256_loadu_ps(values + 8 * k), u, _CMP_EQ_OQ))))
             << (8 * k);
    return m;
}

uint64_t equalMask(const float* values, float v)
{
    if (cpu().avx) return equalMaskAvx(values, v);
    uint64_t m = 0;
    for (int i = 0; i < 64; ++i) m |= uint64_t(values[i] == v) << i;
    return m;
}

/// The values of `mask`'s on voxels, in voxel order, to `out` (which has room for 16
/// more than the leaf's values); returns how many. By AVX-512's compress, 16 voxels
/// a step, where the CPU has it (the register form: its store-to-memory form is slow
/// on some CPUs), else bit by bit.
__attribute__((target("avx512f"))) size_t gatherActive512(const float* values, const LeafMask& mask, float* out)
{
    size_t count = 0;
    for (openvdb::Index w = 0; w < LeafMask::WORD_COUNT; ++w) {
        const LeafMask::Word word = mask.getWord<LeafMask::Word>(w);
        for (int q = 0; q < 4 && (word >> (16 * q)); ++q) {
            const __mmask16 m = __mmask16(word >> (16 * q));
            if (!m) continue;
            _mm512_storeu_ps(out + count, _mm512_maskz_compress_ps(m, _mm512_loadu_ps(values + w * 64 + 16 * q)));
            count += size_t(__builtin_popcount(unsigned(m)));
        }
    }
    return count;
}

size_t gatherActive(const float* values, const LeafMask& mask, float* out)
{
    if (cpu().avx512f) return gatherActive512(values, mask, out);
    size_t count = 0;
    for (openvdb::Index w = 0; w < LeafMask::WORD_COUNT; ++w)
        for (LeafMask::Word word = mask.getWord<LeafMask::Word>(w); word; word &= word - 1)
            out[count++] = values[w * 64 + openvdb::Index(__builtin_ctzll(word))];
    return count;
}

/// What io::MaskCompress decides for a leaf: the indicator byte and the inactive values
/// it names (inactive[0] first).
struct LeafCode {
    int8_t metadata;
    float inactive[2];
};

/// io::MaskCompress<float>(mask, no children, values, background) (its loop, its
/// decision, bit for bit: the first two distinct inactive values in voxel order, a
/// third ends the search; values compared by ==), with the inactive voxels compared
/// 64 at a time (equalMask) instead of one bit each, and no child-mask test per voxel.
/// VdbWrite.LeafCodeIsMaskCompresss checks every case against MaskCompress.
LeafCode encodeLeaf(const Leaf& leaf, float background)
{
    using namespace openvdb::io;
    const LeafMask& mask = leaf.getValueMask();
    const float* values = leaf.buffer().data();
    float u[2] = {background, background};
    int unique = 0;
    for (openvdb::Index w = 0; w < LeafMask::WORD_COUNT && unique < 3; ++w) {
        const LeafMask::Word off = ~mask.getWord<LeafMask::Word>(w);
        if (!off) continue;
        const float* v = values + w * 64;
        // The inactive voxels of this word not equal to a value found so far, 64 at a
        // time; the first of them (in voxel order, as MaskCompress meets them) is the
        // next distinct value.
        LeafMask::Word pending = off;
        for (int k = 0; k < unique; ++k) pending &= ~equalMask(v, u[k]);
        while (pending && unique < 3) {
            const int b = __builtin_ctzll(pending);
            const float x = v[b];
            if (unique < 2) u[unique] = x;
            ++unique;
            pending &= ~equalMask(v, x) & ~(LeafMask::Word(1) << b); // bit b too: a NaN equals nothing
        }
    }
    const float bg = background, minus = -background;
    LeafCode code{NO_MASK_OR_INACTIVE_VALS, {u[0], u[1]}};
    if (unique == 1) {
        if (!(u[0] == bg)) code.metadata = u[0] == minus ? NO_MASK_AND_MINUS_BG : NO_MASK_AND_ONE_INACTIVE_VAL;
    } else if (unique == 2) {
        if (!(u[0] == bg) && !(u[1] == bg)) {
            code.metadata = MASK_AND_TWO_INACTIVE_VALS;
        } else if (u[1] == bg) {
            code.metadata = u[0] == minus ? MASK_AND_NO_INACTIVE_VALS : MASK_AND_ONE_INACTIVE_VAL;
        } else { // u[0] is the background: swapped, as MaskCompress does
            code.metadata = u[1] == minus ? MASK_AND_NO_INACTIVE_VALS : MASK_AND_ONE_INACTIVE_VAL;
            std::swap(code.inactive[0], code.inactive[1]);
        }
    } else if (unique > 2) {
        code.metadata = NO_MASK_AND_ALL_VALS;
    }
    return code;
}

/// Appends what `leaf.writeBuffers(os, toHalf)` writes to a stream whose compression
/// is the active mask alone (or none), `code` being the leaf's encodeLeaf: the value
/// mask, then io::writeCompressedValues' bytes (its indicator byte, up to two inactive
/// values, the selection mask, the values kept). The same bytes without a stream call
/// or an allocation per leaf: the active values are gathered a mask word at a time
/// (vdb_write_test compares with io::File's bytes).
void appendLeaf(ByteBuffer& out, const Leaf& leaf, const LeafCode& code, bool maskCompress, bool toHalf)
{
    using namespace openvdb::io;
    const LeafMask& mask = leaf.getValueMask();
    appendMask(out, mask);
    const float* values = leaf.buffer().data();
    if (!maskCompress) {
        const int8_t metadata = NO_MASK_AND_ALL_VALS;
        append(out, &metadata, 1);
        appendValues(out, values, Leaf::SIZE, toHalf);
        return;
    }
    const int8_t metadata = code.metadata;
    append(out, &metadata, 1);
    if (metadata == NO_MASK_AND_ONE_INACTIVE_VAL || metadata == MASK_AND_ONE_INACTIVE_VAL ||
        metadata == MASK_AND_TWO_INACTIVE_VALS) {
        const int stored = metadata == MASK_AND_TWO_INACTIVE_VALS ? 2 : 1;
        for (int i = 0; i < stored; ++i) {
            const float v = toHalf ? float(truncateRealToHalf(code.inactive[i])) : code.inactive[i];
            append(out, &v, sizeof v);
        }
    }
    if (metadata == NO_MASK_AND_ALL_VALS) {
        appendValues(out, values, Leaf::SIZE, toHalf);
        return;
    }
    float active[Leaf::SIZE + 16]; // gatherActive stores 16 at a time
    const size_t count = gatherActive(values, mask, active);
    if (metadata == MASK_AND_NO_INACTIVE_VALS || metadata == MASK_AND_ONE_INACTIVE_VAL ||
        metadata == MASK_AND_TWO_INACTIVE_VALS) {
        LeafMask selection; // which inactive voxels hold inactive[1]
        for (openvdb::Index w = 0; w < LeafMask::WORD_COUNT; ++w) {
            const LeafMask::Word off = ~mask.getWord<LeafMask::Word>(w);
            selection.getWord<LeafMask::Word>(w) = off ? off & equalMask(values + w * 64, code.inactive[1]) : 0;
        }
        appendMask(out, selection);
    }
    appendValues(out, active, count, toHalf);
}

/// The bounding box of `leaf`'s active voxels (empty when none), from its mask: voxel
/// (x, y, z) of a leaf is bit y·8 + z of word x.
openvdb::CoordBBox activeBox(const Leaf& leaf)
{
    const LeafMask& mask = leaf.getValueMask();
    int xMin = 8, xMax = -1;
    LeafMask::Word any = 0; // bit y·8 + z set where some x has (x, y, z) active
    for (int x = 0; x < 8; ++x) {
        const LeafMask::Word word = mask.getWord<LeafMask::Word>(openvdb::Index(x));
        if (!word) continue;
        xMin = std::min(xMin, x);
        xMax = x;
        any |= word;
    }
    if (!any) return {};
    unsigned zs = 0; // bit z set where some (x, y) has z active
    int yMin = 8, yMax = -1;
    for (int y = 0; y < 8; ++y) {
        const unsigned row = unsigned(any >> (8 * y)) & 0xffu;
        if (!row) continue;
        yMin = std::min(yMin, y);
        yMax = y;
        zs |= row;
    }
    const int zMin = __builtin_ctz(zs), zMax = 31 - __builtin_clz(zs);
    const openvdb::Coord o = leaf.origin();
    return {o.offsetBy(xMin, yMin, zMin), o.offsetBy(xMax, yMax, zMax)};
}

/// The leaves of `tree` in its own order (the order writeBuffers writes them in).
std::vector<const Leaf*> leavesOf(const openvdb::FloatTree& tree)
{
    std::vector<const Leaf*> leaves;
    leaves.reserve(tree.leafCount());
    for (auto it = tree.cbeginLeaf(); it; ++it) leaves.push_back(it.getLeaf());
    return leaves;
}

/// A float grid (sharing the tree, metadata and transform of another) whose leaf
/// buffers are serialised in parallel (see the file comment). The archive calls
/// writeBuffers through GridBase; everything else is FloatGrid's.
class ParallelWriteGrid final : public openvdb::FloatGrid {
public:
    explicit ParallelWriteGrid(openvdb::FloatGrid& grid) : openvdb::FloatGrid(grid, openvdb::ShallowCopy()) {}

    /// Shallow copies of our kind, sharing the walk: io::Archive adds the file's
    /// statistics to a copy. (Through FloatGrid&: Grid's copy constructor would copy
    /// the tree.)
    openvdb::GridBase::Ptr copyGrid() override
    {
        auto copy = std::make_shared<ParallelWriteGrid>(static_cast<openvdb::FloatGrid&>(*this));
        copy->mWalk = mWalk;
        copy->mDone = mDone;
        return copy;
    }
    openvdb::GridBase::ConstPtr copyGrid() const override
    {
        return const_cast<ParallelWriteGrid&>(*this).copyGrid();
    }
    ParallelWriteGrid(const ParallelWriteGrid&) = delete;
    ParallelWriteGrid& operator=(const ParallelWriteGrid&) = delete;

    /// One parallel pass over the leaves, done once for the grid and its copies: the
    /// leaves in tree order (writeBuffers' order), encodeLeaf of each (the archive's
    /// file_delayed_load metadata and the leaves' indicator bytes both come from it)
    /// and the union of their active voxels' boxes, read from the mask words.
    struct Walk {
        std::vector<const Leaf*> leaves;
        std::vector<LeafCode> codes;
        openvdb::CoordBBox box;
    };
    const Walk& walk() const
    {
        if (!*mDone) {
            Walk& w = *mWalk;
            w.leaves = leavesOf(tree());
            w.codes.resize(w.leaves.size());
            const float background = tree().background();
            w.box = tbb::parallel_reduce(
                tbb::blocked_range<size_t>(0, w.leaves.size(), 256), openvdb::CoordBBox(),
                [&](const tbb::blocked_range<size_t>& r, openvdb::CoordBBox box) {
                    for (size_t i = r.begin(); i != r.end(); ++i) {
                        w.codes[i] = encodeLeaf(*w.leaves[i], background);
                        box.expand(activeBox(*w.leaves[i]));
                    }
                    return box;
                },
                [](openvdb::CoordBBox x, const openvdb::CoordBBox& y) {
                    x.expand(y);
                    return x;
                });
            *mDone = true;
        }
        return *mWalk;
    }

    /// The archive's `file_bbox_min`/`file_bbox_max` (GridBase::addStatsMetadata):
    /// Tree::evalActiveVoxelBoundingBox visits the active voxels of each leaf not yet
    /// inside the box so far, one by one on one thread; the same box is the union of
    /// each leaf's box, read from its mask words, in parallel (walk), and of the active
    /// tiles' boxes (min and max: the same for any split).
    openvdb::CoordBBox evalActiveVoxelBoundingBox() const override
    {
        openvdb::CoordBBox box = walk().box;
        auto tile = tree().cbeginValueOn();
        tile.setMaxDepth(tile.getLeafDepth() - 1); // tiles, not the leaves' voxels
        for (openvdb::CoordBBox b; tile; ++tile)
            if (tile.getBoundingBox(b)) box.expand(b);
        return box;
    }

    void writeBuffers(std::ostream& os) const override
    {
        if (hasMultiPassIO()) { // never for float trees; kept for completeness
            openvdb::FloatGrid::writeBuffers(os);
            return;
        }
        const std::vector<const Leaf*>& leaves = walk().leaves; // writeBuffers' order
        const bool toHalf = saveFloatAsHalf();
        // OpenVDB's per-stream I/O state (iword/pword), copied once: the chunks copy
        // it from here while `os` is being written.
        std::ostream state(nullptr);
        state.copyfmt(os);
        // Without Blosc or zip the leaves are serialised by appendLeaf, else by their
        // own writeBuffers into a stream that carries that state.
        const uint32_t compression = openvdb::io::getDataCompression(os);
        const bool ours = !(compression & (openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ZIP));
        const bool maskCompress = compression & openvdb::io::COMPRESS_ACTIVE_MASK;
        // Each leaf's MaskCompress decision, against the tree's background (the one
        // Tree::writeTopology puts on the stream for writeCompressedValues).
        const std::vector<LeafCode>* codes = ours && maskCompress ? &walk().codes : nullptr;
        const size_t chunks = (leaves.size() + kLeavesPerChunk - 1) / kLeavesPerChunk;
        const size_t perWave = std::min(chunks, size_t(4) * size_t(std::max(1, threadCount())));
        // Two sets of buffers: the wave being written to `os` on this thread and the
        // next one being serialised by the other threads (the write is sequential,
        // and the other cores waited while it ran).
        std::vector<MemoryBuffer> buffers(2 * perWave);
        const auto serialise = [&](size_t first, MemoryBuffer* set) {
            const size_t count = std::min(perWave, chunks - first);
            tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 1), [&](const tbb::blocked_range<size_t>& r) {
                for (size_t i = r.begin(); i != r.end(); ++i) {
                    MemoryBuffer& buffer = set[i];
                    buffer.clear();
                    const size_t begin = (first + i) * kLeavesPerChunk;
                    const size_t end = std::min(leaves.size(), begin + kLeavesPerChunk);
                    if (ours) {
                        for (size_t l = begin; l != end; ++l)
                            appendLeaf(buffer.bytes(), *leaves[l], codes ? (*codes)[l] : LeafCode{}, maskCompress,
                                       toHalf);
                        continue;
                    }
                    std::ostream chunk(&buffer);
                    chunk.copyfmt(state);
                    for (size_t l = begin; l != end; ++l) leaves[l]->writeBuffers(chunk, toHalf);
                }
            });
        };
        if (chunks == 0) return;
        serialise(0, buffers.data());
        tbb::task_group next;
        try {
            for (size_t first = 0, wave = 0; first < chunks; first += perWave, ++wave) {
                MemoryBuffer* current = buffers.data() + (wave % 2) * perWave;
                MemoryBuffer* following = buffers.data() + ((wave + 1) % 2) * perWave;
                if (first + perWave < chunks) next.run([&, first, following] { serialise(first + perWave, following); });
                const size_t count = std::min(perWave, chunks - first);
                for (size_t i = 0; i < count; ++i) os.write(current[i].data(), std::streamsize(current[i].size()));
                next.wait();
            }
        } catch (...) {
            next.wait(); // the task refers to this frame's buffers
            throw;
        }
    }

private:
    static constexpr size_t kLeavesPerChunk = 128; ///< about 256 KB of Blosc blocks
    std::shared_ptr<Walk> mWalk = std::make_shared<Walk>(); ///< walk(), shared with the copies
    std::shared_ptr<bool> mDone = std::make_shared<bool>(false); ///< whether *mWalk is made
};

/// io::Archive with its stream writer opened to us (io::File::write opens its own
/// std::ofstream, whose filebuf makes one system call per leaf).
class StreamArchive final : public openvdb::io::Archive {
public:
    /// Archive::write(os, grids, seekable, meta) of OpenVDB 10; without Blosc or zip,
    /// and no two grids sharing a tree, its steps here (writeOneGrid) with the
    /// file_delayed_load metadata from the grids' walk (their leaves' encodeLeaf).
    void writeTo(std::ostream& os, const std::vector<std::shared_ptr<const ParallelWriteGrid>>& grids,
                 const openvdb::MetaMap& meta) const
    {
        namespace io = openvdb::io;
        std::set<const openvdb::TreeBase*> trees;
        for (const auto& g : grids) trees.insert(&g->baseTree());
        if ((compression() & (io::COMPRESS_BLOSC | io::COMPRESS_ZIP)) || trees.size() != grids.size()) {
            write(os, openvdb::GridCPtrVec(grids.begin(), grids.end()), /*seekable=*/true, meta);
            return;
        }
        io::StreamMetadata::Ptr streamMetadata = io::getStreamMetadataPtr(os);
        if (!streamMetadata) {
            streamMetadata = std::make_shared<io::StreamMetadata>();
            io::setStreamMetadataPtr(os, streamMetadata, /*transfer=*/false);
        }
        io::setDataCompression(os, compression());
        io::setWriteGridStatsMetadata(os, isGridStatsMetadataEnabled());
        writeHeader(os, /*seekable=*/true);
        meta.writeMeta(os);
        const int32_t gridCount = int32_t(grids.size());
        os.write(reinterpret_cast<const char*>(&gridCount), sizeof gridCount);
        // Unique names as Archive::write makes them: a name that is empty or shared
        // gets the suffix 0, a repeat the next free one.
        std::map<std::string, int> nameCount;
        for (const auto& g : grids) ++nameCount[g->getName()];
        std::set<std::string> uniqueNames;
        for (const auto& g : grids) {
            std::string name = g->getName();
            if (name.empty() || nameCount[name] > 1) name = openvdb::io::GridDescriptor::addSuffix(name, 0);
            for (int n = 1; uniqueNames.count(name); ++n) name = openvdb::io::GridDescriptor::addSuffix(g->getName(), n);
            uniqueNames.insert(name);
            openvdb::io::GridDescriptor gd(name, g->type(), g->saveFloatAsHalf());
            writeOneGrid(gd, *g, os, streamMetadata);
            io::setDataCompression(os, compression()); // per-grid flags, reset as Archive::write does
        }
    }

private:
    /// Archive::writeGrid (seekable): the descriptor, the grid's compression flags, its
    /// metadata with file_delayed_load (a MaskCompress indicator byte per leaf, which
    /// OpenVDB's own populateDelayedLoadMetadata finds by a second walk over every
    /// inactive voxel) and the statistics, the transform, the topology, the buffers,
    /// and the descriptor's offsets patched.
    void writeOneGrid(openvdb::io::GridDescriptor& gd, const ParallelWriteGrid& grid, std::ostream& os,
                      openvdb::io::StreamMetadata::Ptr& fileMetadata) const
    {
        namespace io = openvdb::io;
        io::StreamMetadata::Ptr gridMetadata = std::make_shared<io::StreamMetadata>(*fileMetadata);
        gridMetadata->setHalfFloat(grid.saveFloatAsHalf());
        gridMetadata->gridMetadata() = static_cast<const openvdb::MetaMap&>(grid);
        io::setStreamMetadataPtr(os, gridMetadata, /*transfer=*/false);
        struct Restore { // the file's stream metadata back, however this ends
            std::ostream& os;
            openvdb::io::StreamMetadata::Ptr& file;
            ~Restore() { io::setStreamMetadataPtr(os, file, /*transfer=*/false); }
        } restore{os, fileMetadata};

        gd.writeHeader(os);
        const int64_t offsetPos = int64_t(os.tellp());
        gd.writeStreamPos(os);
        gd.setGridPos(os.tellp());
        setGridCompression(os, grid);

        const openvdb::GridBase::Ptr copy = std::const_pointer_cast<ParallelWriteGrid>(
                                                std::static_pointer_cast<const ParallelWriteGrid>(grid.copyGrid()));
        {
            io::DelayedLoadMetadata delayed;
            const std::vector<LeafCode>& codes = grid.walk().codes;
            if (!codes.empty()) {
                delayed.resizeMask(codes.size());
                for (size_t i = 0; i < codes.size(); ++i) delayed.setMask(i, codes[i].metadata);
            }
            copy->insertMeta(openvdb::GridBase::META_FILE_DELAYED_LOAD, delayed);
        }
        if (io::getWriteGridStatsMetadata(os)) {
            copy->addStatsMetadata();
            copy->insertMeta(openvdb::GridBase::META_FILE_COMPRESSION,
                             openvdb::StringMetadata(io::compressionToString(io::getDataCompression(os))));
        }
        copy->writeMeta(os);
        grid.writeTransform(os);
        grid.writeTopology(os);
        gd.setBlockPos(os.tellp());
        grid.writeBuffers(os);
        gd.setEndPos(os.tellp());
        os.seekp(offsetPos, std::ios_base::beg);
        gd.writeStreamPos(os);
        gd.seekToEnd(os);
    }
};

} // namespace

namespace {

/// Imath's conversion, as math::half's constructor does it.
uint16_t softHalf(float f) { return openvdb::math::half(f).bits(); }

/// Eight of floatsToHalf by F16C (the first `n` of `dst` kept); a group holding a NaN
/// by softHalf (vcvtps2ph sets a signalling NaN's quiet bit, Imath does not unless
/// the payload it keeps is 0).
__attribute__((target("avx,f16c"))) void hardGroup(const float* src, uint16_t* dst, size_t n)
{
    const __m256 v = _mm256_loadu_ps(src);
    if (_mm256_movemask_ps(_mm256_cmp_ps(v, v, _CMP_UNORD_Q))) {
        for (size_t i = 0; i < n; ++i) dst[i] = softHalf(src[i]);
        return;
    }
    // Rounding to nearest even whatever MXCSR says, as Imath does.
    _mm_storeu_si128(reinterpret_cast<__m128i*>(dst), _mm256_cvtps_ph(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC));
}

__attribute__((target("avx,f16c"))) void hardHalf(const float* in, uint16_t* out, size_t count)
{
    size_t i = 0;
    for (; i + 8 <= count; i += 8) hardGroup(in + i, out + i, 8);
    if (i < count) { // the last 1–7 through a padded group
        float src[8] = {};
        uint16_t dst[8];
        std::memcpy(src, in + i, (count - i) * sizeof(float));
        hardGroup(src, dst, count - i);
        std::memcpy(out + i, dst, (count - i) * sizeof(uint16_t));
    }
}

} // namespace

bool hasF16c() { return cpu().f16c; }

void setSimdForTesting(bool on) { gSimd.store(on, std::memory_order_relaxed); }

void floatsToHalf(const float* in, uint16_t* out, size_t count, bool hardware)
{
    if (hardware && hasF16c()) {
        hardHalf(in, out, count);
        return;
    }
    for (size_t i = 0; i < count; ++i) out[i] = softHalf(in[i]);
}

void writeVdbGrids(const std::string& path, const std::vector<openvdb::FloatGrid::Ptr>& grids,
                   const openvdb::MetaMap& fileMeta, uint32_t compression)
{
    std::vector<std::shared_ptr<const ParallelWriteGrid>> parallel;
    for (const openvdb::FloatGrid::Ptr& g : grids)
        if (g) parallel.push_back(std::make_shared<ParallelWriteGrid>(*g));
    StreamArchive archive;
    archive.setCompression(compression);
    FileBuffer buffer(path);
    {
        std::ostream os(&buffer);
        archive.writeTo(os, parallel, fileMeta);
        os.flush();
        if (!os && !buffer.error()) throw IoError("the output stream failed");
    }
    if (!buffer.close()) throw IoError(std::strerror(buffer.error()));
}

} // namespace hamilton::fractal::detail
