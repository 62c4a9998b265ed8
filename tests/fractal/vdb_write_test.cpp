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

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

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
