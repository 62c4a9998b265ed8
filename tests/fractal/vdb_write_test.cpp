// The parallel .vdb writer (fractal/vdb_write.h) writes OpenVDB's own bytes: the file
// equals io::File::write's byte for byte once the random UUID of the header is set
// aside, for full and half floats and any thread count; a failed write is an IoError
// with the system's reason.

#include "fractal/vdb_write.h"
#include "fractal/volume.h"

#include "util/error.h"
#include "util/parallel.h"

#include <gtest/gtest.h>

#include <openvdb/io/File.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

using namespace hamilton;
using namespace hamilton::fractal;

namespace {

std::string tempDir(const std::string& name)
{
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("hamilton_vdb_write_" + name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir.string();
}

std::string readBytes(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// The classic set at 128³ with the three grids: ~2 000 leaves per grid, so the
/// writer runs several chunks (128 leaves) and waves (4 chunks per thread).
const Volume& classicVolume()
{
    static const Volume v = [] {
        FractalParams f;
        f.c = Quatd(-0.291, -0.399, 0.339, 0.437);
        VolumeParams p;
        p.voxelSize = 3.0 / 128;
        BuildOptions o;
        o.orbitTrap = OrbitTrap{};
        return buildVolume(f, p, o);
    }();
    return v;
}

/// How the grids are stored: all float, all half, or as writeVdb stores them (surface
/// float, the others half).
enum class Storage { Float, Half, AsWriteVdb };

std::vector<openvdb::FloatGrid::Ptr> copies(const Volume& v, Storage storage)
{
    std::vector<openvdb::FloatGrid::Ptr> grids;
    for (const openvdb::FloatGrid::Ptr& g : {v.surface, v.density, v.iterations, v.orbitTrap}) {
        openvdb::FloatGrid::Ptr c = g->copy();
        c->insertMeta("frame", openvdb::Int32Metadata(7));
        c->setSaveFloatAsHalf(storage == Storage::Half || (storage == Storage::AsWriteVdb && g != v.surface));
        grids.push_back(c);
    }
    return grids;
}

constexpr uint32_t kCompression = openvdb::io::COMPRESS_ACTIVE_MASK | openvdb::io::COMPRESS_BLOSC;
constexpr uint32_t kWriteVdbCompression = openvdb::io::COMPRESS_ACTIVE_MASK; ///< what writeVdb asks

/// Writes the grids with io::File and with writeVdbGrids and compares the files, the
/// UUID of ours replaced by io::File's (both are 36 characters at the same offset,
/// found as the tag each archive reports).
void expectSameBytes(const std::string& name, const std::vector<openvdb::FloatGrid::Ptr>& grids, int threads,
                     uint32_t compression)
{
    const std::string dir = tempDir(name);
    openvdb::MetaMap meta;
    meta.insertMeta("creator", openvdb::StringMetadata("hamilton test"));
    openvdb::io::File file(dir + "/openvdb.vdb");
    file.setCompression(compression);
    file.write(openvdb::GridCPtrVec(grids.begin(), grids.end()), meta);
    file.close();
    {
        const ThreadLimit limit(threads);
        fractal::detail::writeVdbGrids(dir + "/ours.vdb", grids, meta, compression);
    }
    const std::string a = readBytes(dir + "/openvdb.vdb");
    std::string b = readBytes(dir + "/ours.vdb");
    ASSERT_GT(a.size(), 1000u);
    ASSERT_EQ(a.size(), b.size());
    // The header: magic (8), file version (4), library version (8), offsets flag (1),
    // then the UUID as 36 characters.
    constexpr size_t kUuid = 21, kUuidLength = 36;
    ASSERT_NE(a.compare(kUuid, kUuidLength, b, kUuid, kUuidLength), 0) << "two writes share a UUID";
    b.replace(kUuid, kUuidLength, a, kUuid, kUuidLength);
    EXPECT_TRUE(a == b) << "first difference at byte "
                        << std::distance(a.begin(), std::mismatch(a.begin(), a.end(), b.begin()).first);
    // And OpenVDB reads ours: every grid, the same values.
    openvdb::io::File in(dir + "/ours.vdb");
    in.open();
    for (const openvdb::FloatGrid::Ptr& g : grids) {
        const auto back = openvdb::gridPtrCast<openvdb::FloatGrid>(in.readGrid(g->getName()));
        ASSERT_TRUE(back) << g->getName();
        EXPECT_EQ(back->tree().leafCount(), g->tree().leafCount());
        EXPECT_EQ(back->activeVoxelCount(), g->activeVoxelCount());
    }
    in.close();
    std::filesystem::remove_all(dir);
}

/// The same for the classic volume's grids stored as `storage`.
void expectSameBytes(const std::string& name, Storage storage, int threads, uint32_t compression = kCompression)
{
    expectSameBytes(name, copies(classicVolume(), storage), threads, compression);
}

} // namespace

TEST(VdbWrite, SameBytesAsOpenVdbFile)
{
    openvdb::initialize();
    ASSERT_GT(classicVolume().surface->tree().leafCount(), 4u * 128u);
    expectSameBytes("full", Storage::Float, 0);
}

TEST(VdbWrite, SameBytesWithHalfFloatsAndOneThread)
{
    openvdb::initialize();
    expectSameBytes("half", Storage::Half, 0);
    expectSameBytes("one", Storage::Float, 1);
}

TEST(VdbWrite, SameBytesAsOpenVdbFileAsWriteVdbStoresThemOnAnyThreadCount)
{
    openvdb::initialize();
    // One thread serialises 4 chunks of 128 leaves a wave, two threads 8 and seven
    // 28: the surface's leaves go in 2, 1 and 1 waves, each wave written while the
    // next is serialised.
    const size_t chunks = (classicVolume().surface->tree().leafCount() + 127) / 128;
    ASSERT_GT(chunks, 4u);
    ASSERT_LE(chunks, 8u);
    expectSameBytes("as_write_vdb_1", Storage::AsWriteVdb, 1, kWriteVdbCompression);
    expectSameBytes("as_write_vdb_2", Storage::AsWriteVdb, 2, kWriteVdbCompression);
    expectSameBytes("as_write_vdb_7", Storage::AsWriteVdb, 7, kWriteVdbCompression);
}

TEST(VdbWrite, SameStatisticsWhereActiveTilesReachBeyondTheLeaves)
{
    openvdb::initialize();
    // The file's file_bbox_min/max are the union of the leaves' active voxels and the
    // active tiles: here a 128³ tile (level 2) and a 8³ tile (level 1) on either side
    // of two leaves with one and two active voxels, and an inactive tile farther out.
    openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(3.0f);
    grid->setName("tiles");
    openvdb::FloatTree& tree = grid->tree();
    tree.setValueOn(openvdb::Coord(5, 6, 7), 1.0f);
    tree.setValueOn(openvdb::Coord(-20, 3, 9), -2.0f);
    tree.setValueOn(openvdb::Coord(-17, 1, 14), 0.5f);
    tree.addTile(2, openvdb::Coord(128, 0, 0), 2.0f, true);
    tree.addTile(1, openvdb::Coord(-8, -64, 0), 4.0f, true);
    tree.addTile(2, openvdb::Coord(-1024, 0, 0), 6.0f, false);
    openvdb::CoordBBox box;
    ASSERT_TRUE(tree.evalActiveVoxelBoundingBox(box));
    ASSERT_EQ(box, openvdb::CoordBBox(openvdb::Coord(-20, -64, 0), openvdb::Coord(255, 127, 127)));
    expectSameBytes("tiles", {grid}, 2, kWriteVdbCompression);
}

TEST(VdbWrite, FullDiskIsAnIoErrorWithTheSystemsReason)
{
    openvdb::initialize();
    if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
    openvdb::MetaMap meta;
    try {
        fractal::detail::writeVdbGrids("/dev/full", copies(classicVolume(), Storage::Float), meta, kCompression);
        FAIL() << "no error";
    } catch (const IoError& e) {
        EXPECT_STREQ(e.what(), "No space left on device");
    }
}

TEST(VdbWrite, UnwritablePathIsAnIoError)
{
    openvdb::initialize();
    openvdb::MetaMap meta;
    try {
        fractal::detail::writeVdbGrids("/nonexistent-dir/x.vdb", copies(classicVolume(), Storage::Float), meta, kCompression);
        FAIL() << "no error";
    } catch (const IoError& e) {
        EXPECT_STREQ(e.what(), "No such file or directory");
    }
}

namespace {

uint32_t bitsOf(float f)
{
    uint32_t u;
    std::memcpy(&u, &f, sizeof u);
    return u;
}

float floatOf(uint32_t u)
{
    float f;
    std::memcpy(&f, &u, sizeof f);
    return f;
}

} // namespace

TEST(VdbWrite, HalfConversionIsOpenVdbsOnADenseSampleOfAllFloats)
{
    // floatsToHalf (F16C where the CPU has it) against math::half's bits, which
    // io::HalfWriter writes: every float whose low 8 bits are 0x00, 0x01, 0x80 or 0xff or
    // one pseudo-random byte, for each of the 2^24 values of its top 24 bits (sign,
    // exponent, 15 mantissa bits): every exponent (float denormals, the half denormal
    // range, overflow, infinities, NaNs quiet and signalling) and, since a half keeps
    // 10 mantissa bits and a rounding tie has its low 12 or more bits zero, each tie
    // (low byte 0x00), the float after it (0x01) and the one before (0xff).
    // Groups of 8 go through F16C, so a group holding NaN and other values is in it too.
    const bool hardware = fractal::detail::hasF16c();
    std::vector<float> in;
    std::vector<uint16_t> out;
    size_t mismatches = 0, tested = 0;
    uint32_t firstBad = 0;
    const uint32_t lows[] = {0x00u, 0x01u, 0x80u, 0xffu};
    for (uint32_t top = 0; top < (1u << 24); top += 4096) {
        in.clear();
        for (uint32_t t = top; t < top + 4096; ++t) {
            for (const uint32_t low : lows) in.push_back(floatOf(t << 8 | low));
            in.push_back(floatOf(t << 8 | ((t * 2654435761u) >> 24)));
        }
        out.assign(in.size(), 0);
        // An odd count, so the padded last group is exercised as well.
        fractal::detail::floatsToHalf(in.data(), out.data(), in.size() - 3);
        fractal::detail::floatsToHalf(in.data() + in.size() - 3, out.data() + in.size() - 3, 3);
        for (size_t i = 0; i < in.size(); ++i)
            if (out[i] != openvdb::math::half(in[i]).bits() && mismatches++ == 0) firstBad = bitsOf(in[i]);
        tested += in.size();
    }
    EXPECT_EQ(tested, size_t(5) << 24);
    EXPECT_EQ(mismatches, 0u) << "first at float bits 0x" << std::hex << firstBad
                              << (hardware ? " (F16C)" : " (no F16C here: Imath's conversion)");
}

TEST(VdbWrite, HalfConversionRoundsTiesToEvenAndKeepsNaNPayloads)
{
    // Values whose halves follow from IEEE 754 binary16: 1 = 0x3c00; 65504 (the
    // largest half) = 0x7bff; 65520 is the tie between 65504 and 65536 and rounds to
    // even, which is infinity 0x7c00; 2^-25 is the tie between 0 and the smallest
    // denormal 2^-24 and rounds to 0, the next float above it to 0x0001; 1 + 2^-11 is
    // the tie between 1 and 1 + 2^-10 and rounds to 0x3c00, 1 + 3·2^-11 to 0x3c02;
    // -0 = 0x8000; a signalling NaN keeps its top payload bits (Imath: 0x7f802000 →
    // 0x7c01), one whose kept bits are 0 gets the lowest (0x7f800001 → 0x7c01), a quiet
    // NaN stays quiet (0xffc00000 → 0xfe00). Mixed in groups of 8 with a NaN among
    // them, and a count that is not a multiple of 8.
    const uint32_t in[] = {0x3f800000u, 0x477fe000u, 0x477ff000u, 0x33000000u, 0x33000001u,
                           0x3f801000u, 0x3f803000u, 0x80000000u, 0x7f802000u, 0x7f800001u,
                           0xffc00000u, 0x3f800000u, 0x7f800000u};
    const uint16_t expected[] = {0x3c00, 0x7bff, 0x7c00, 0x0000, 0x0001, 0x3c00, 0x3c02,
                                 0x8000, 0x7c01, 0x7c01, 0xfe00, 0x3c00, 0x7c00};
    constexpr size_t n = sizeof in / sizeof in[0];
    float values[n];
    for (size_t i = 0; i < n; ++i) values[i] = floatOf(in[i]);
    uint16_t hard[n], soft[n];
    fractal::detail::floatsToHalf(values, hard, n);
    fractal::detail::floatsToHalf(values, soft, n, /*hardware=*/false);
    for (size_t i = 0; i < n; ++i) {
        EXPECT_EQ(hard[i], expected[i]) << "float bits 0x" << std::hex << in[i];
        EXPECT_EQ(soft[i], expected[i]) << "float bits 0x" << std::hex << in[i];
    }
}

TEST(VdbWrite, SameBytesForEveryWayALeafsInactiveValuesAreStored)
{
    openvdb::initialize();
    // Each leaf of this grid (background 3) holds one of the patterns of inactive
    // values io::MaskCompress tells apart, which our encoder must decide alike (the
    // file's per-leaf indicator bytes, in file_delayed_load and before each leaf's
    // values, and the values and selection mask kept): none inactive; all the
    // background; all minus it; all another value; -bg then bg; bg then -bg; 5 then bg;
    // bg then 5; 5 then 7; three values (all kept); a NaN among the background (NaN
    // equals nothing, so it is a value of its own); two NaNs (three values). io::File
    // computes them with OpenVDB's MaskCompress; the files must be the same bytes, in
    // full and in half floats, plus a grid without leaves (tiles only) and an empty one.
    const float bg = 3.0f, nan = std::numeric_limits<float>::quiet_NaN();
    openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(bg);
    grid->setName("patterns");
    openvdb::FloatTree& tree = grid->tree();
    const std::vector<std::vector<float>> patterns = {
        {},     {bg},      {-bg},    {5.0f},          {-bg, bg},      {bg, -bg},
        {5, bg}, {bg, 5.0f}, {5, 7.0f}, {5, 7.0f, 9.0f}, {bg, nan, bg}, {nan, bg, nan}};
    for (size_t p = 0; p < patterns.size(); ++p) {
        const openvdb::Coord origin(int(p) * 8, 0, 0);
        for (int i = 0; i < 512; ++i) // every voxel active first, then the pattern's inactive
            tree.setValueOn(origin.offsetBy(i >> 6, (i >> 3) & 7, i & 7), 0.25f * float(i));
        const std::vector<float>& inactive = patterns[p];
        for (size_t k = 0; k < inactive.size(); ++k) // a few voxels each, in voxel order
            for (int i = int(k) * 40; i < int(k) * 40 + 5 + int(p); ++i)
                tree.setValueOff(origin.offsetBy(i >> 6, (i >> 3) & 7, i & 7), inactive[k]);
    }
    ASSERT_EQ(tree.leafCount(), patterns.size());
    openvdb::FloatGrid::Ptr half = grid->deepCopy();
    half->setName("patterns_half");
    half->setSaveFloatAsHalf(true);
    openvdb::FloatGrid::Ptr tiles = openvdb::FloatGrid::create(1.0f);
    tiles->setName("tiles_only");
    tiles->tree().addTile(1, openvdb::Coord(0, 0, 0), 2.0f, true);
    openvdb::FloatGrid::Ptr empty = openvdb::FloatGrid::create(0.0f);
    empty->setName("empty");
    expectSameBytes("patterns", {grid, half, tiles, empty}, 2, kWriteVdbCompression);
    expectSameBytes("patterns_nomask", {grid, half}, 2, openvdb::io::COMPRESS_NONE);
}

TEST(VdbWrite, SameBytesOnTheWaysForCpusWithoutAvx)
{
    openvdb::initialize();
    // The plain C++ paths a CPU without AVX, F16C or AVX-512 takes (the 64-voxel
    // compares, the gather, the half conversion), through the same comparisons with
    // io::File's bytes as the tests above.
    struct Restore {
        ~Restore() { fractal::detail::setSimdForTesting(true); }
    } restore;
    fractal::detail::setSimdForTesting(false);
    EXPECT_FALSE(fractal::detail::hasF16c());
    expectSameBytes("plain_as_write_vdb", Storage::AsWriteVdb, 2, kWriteVdbCompression);
    expectSameBytes("plain_half", Storage::Half, 2, kWriteVdbCompression);
    const float bg = 3.0f, nan = std::numeric_limits<float>::quiet_NaN();
    openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(bg);
    grid->setName("plain_patterns");
    for (int i = 0; i < 512; ++i) grid->tree().setValueOn(openvdb::Coord(i >> 6, (i >> 3) & 7, i & 7), float(i));
    for (int i = 0; i < 512; i += 3) grid->tree().setValueOff(openvdb::Coord(i >> 6, (i >> 3) & 7, i & 7), i % 2 ? -bg : bg);
    for (int i = 0; i < 512; ++i) grid->tree().setValueOn(openvdb::Coord(8 + (i >> 6), (i >> 3) & 7, i & 7), float(i));
    grid->tree().setValueOff(openvdb::Coord(9, 2, 3), nan);
    expectSameBytes("plain_patterns", {grid}, 2, kWriteVdbCompression);
}
