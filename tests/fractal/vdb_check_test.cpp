// Whether a .vdb file is whole (fractal/vdb_check.h), the test that resume and
// farm status apply to every volume: a real file passes; empty, random and
// cut-short files, and files missing a grid, fail with the reason.

#include "fractal/vdb_check.h"
#include "fractal/volume.h"

#include <gtest/gtest.h>

#include <openvdb/openvdb.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

using namespace hamilton;
using namespace hamilton::fractal;

namespace {

const std::vector<std::string> kGrids = {"surface", "density", "iterations"};

std::string tempDir(const std::string& name)
{
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("hamilton_vdb_check_" + name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir.string();
}

std::string readBytes(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

void writeBytes(const std::string& path, const std::string& bytes)
{
    std::ofstream(path, std::ios::binary) << bytes;
}

/// A real file as `hamilton volume` writes it (a small classic set).
std::string writeRealVdb(const std::string& dir)
{
    FractalParams f;
    f.c = Quatd(-0.291, -0.399, 0.339, 0.437);
    VolumeParams v;
    v.voxelSize = 3.0 / 64;
    const std::string path = dir + "/whole.vdb";
    writeVdb(path, buildVolume(f, v), {f, v, 1});
    return path;
}

} // namespace

TEST(VdbCheck, WholeFileWithEveryGridPasses)
{
    const std::string path = writeRealVdb(tempDir("whole"));
    EXPECT_EQ(vdbFileProblem(path, kGrids), std::nullopt);
}

TEST(VdbCheck, EmptyRandomAndMissingFilesFail)
{
    const std::string dir = tempDir("bad");
    EXPECT_EQ(vdbFileProblem(dir + "/none.vdb", kGrids), std::optional<std::string>("it cannot be opened"));
    writeBytes(dir + "/empty.vdb", "");
    EXPECT_EQ(vdbFileProblem(dir + "/empty.vdb", kGrids), std::optional<std::string>("it is empty"));
    std::mt19937 rng(7);
    std::string noise(100000, '\0');
    for (char& c : noise) c = char(rng());
    writeBytes(dir + "/random.vdb", noise);
    const auto problem = vdbFileProblem(dir + "/random.vdb", kGrids);
    ASSERT_TRUE(problem);
    EXPECT_EQ(problem->rfind("it is not a readable VDB file", 0), 0u) << *problem;
}

TEST(VdbCheck, EveryCutShortFileFails)
{
    // A full disk or a kill leaves a prefix of the file: every prefix from the
    // header to one byte short must be refused (File::open alone accepts a file
    // cut inside its last grid, whose descriptor it has already read).
    const std::string dir = tempDir("cut");
    const std::string whole = readBytes(writeRealVdb(dir));
    ASSERT_GT(whole.size(), 1000u);
    int checked = 0;
    for (double fraction : {0.001, 0.01, 0.1, 0.25, 0.5, 0.75, 0.9, 0.99, 0.999}) {
        const size_t n = size_t(fraction * double(whole.size()));
        writeBytes(dir + "/cut.vdb", whole.substr(0, n));
        EXPECT_NE(vdbFileProblem(dir + "/cut.vdb", kGrids), std::nullopt) << n << " of " << whole.size() << " bytes";
        ++checked;
    }
    writeBytes(dir + "/cut.vdb", whole.substr(0, whole.size() - 1));
    const auto oneShort = vdbFileProblem(dir + "/cut.vdb", kGrids);
    ASSERT_TRUE(oneShort);
    EXPECT_NE(oneShort->find("(cut short)"), std::string::npos) << *oneShort;
    EXPECT_EQ(checked, 9);
}

TEST(VdbCheck, HugeLengthsInACorruptFileAreRefusedWithoutReadingThem)
{
    // A header followed by 0xFF bytes: every length field reads as 4 GiB.
    // OpenVDB's readers would allocate that before reading (a full disk left
    // such a file, and the check took 78 s in memset); the walk is bounded.
    const std::string dir = tempDir("huge");
    std::string bytes = readBytes(writeRealVdb(dir));
    for (size_t offset : {size_t(100), size_t(200), size_t(400)}) {
        std::string corrupt = bytes.substr(0, offset) + std::string(4096, '\xff');
        writeBytes(dir + "/corrupt.vdb", corrupt);
        EXPECT_NE(vdbFileProblem(dir + "/corrupt.vdb", kGrids), std::nullopt) << offset;
    }
}

TEST(VdbCheck, MissingGridFails)
{
    openvdb::initialize();
    const std::string path = tempDir("grid") + "/surface-only.vdb";
    openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(1.0f);
    grid->setName("surface");
    grid->tree().setValue(openvdb::Coord(1, 2, 3), 0.5f);
    openvdb::io::File(path).write({grid});
    EXPECT_EQ(vdbFileProblem(path, {"surface"}), std::nullopt);
    EXPECT_EQ(vdbFileProblem(path, kGrids), std::optional<std::string>("it has no grid 'density'"));
}
