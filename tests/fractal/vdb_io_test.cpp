// Writing and reading .vdb files: grids, classes and metadata survive the round
// trip; half floats round to half precision; errors are IoError.

#include "fractal/volume.h"

#include "util/error.h"
#include "hamilton/version.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

using namespace hamilton;
using namespace hamilton::fractal;

namespace {

std::string tempDir(const std::string& name)
{
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("hamilton_vdb_io_" + name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir.string();
}

VdbMetadata metadataFor(const FractalParams& f, const VolumeParams& v, int frame)
{
    VdbMetadata m;
    m.fractal = f;
    m.volume = v;
    m.frame = frame;
    return m;
}

} // namespace

TEST(VdbIo, RoundTripKeepsGridsAndMetadata)
{
    FractalParams f;
    f.c = Quatd(-0.2, 0.6, 0.2, 0.2);
    f.slice = 0.125;
    f.formula = Formula::Z3;
    f.maxIterations = 12;
    f.bailout = 5;
    f.sliceLeft = Quatd(std::cos(0.3), 0, std::sin(0.3), 0);
    VolumeParams v;
    v.voxelSize = 3.0 / 64;
    const Volume vol = buildVolume(f, v);
    const std::string dir = tempDir("roundtrip");
    const std::string path = dir + "/a.vdb";
    writeVdb(path, vol, metadataFor(f, v, 42));
    // Written atomically: only the target is left in the directory.
    size_t files = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        EXPECT_EQ(e.path().filename(), "a.vdb");
        ++files;
    }
    EXPECT_EQ(files, 1u);

    const Volume back = readVdb(path);
    ASSERT_TRUE(back.surface && back.density && back.iterations);
    EXPECT_EQ(back.surface->getGridClass(), openvdb::GRID_LEVEL_SET);
    EXPECT_EQ(back.density->getGridClass(), openvdb::GRID_FOG_VOLUME);
    EXPECT_DOUBLE_EQ(back.voxelSize, v.voxelSize);
    EXPECT_EQ(back.indexBounds, vol.indexBounds);
    EXPECT_EQ(back.surface->activeVoxelCount(), vol.surface->activeVoxelCount());
    auto acc = back.surface->getConstAccessor();
    for (auto it = vol.surface->cbeginValueOn(); it; ++it) {
        ASSERT_TRUE(acc.isValueOn(it.getCoord()));
        ASSERT_EQ(acc.getValue(it.getCoord()), *it);
    }
    EXPECT_EQ(back.surface->getCreator(), std::string("hamilton ") + kVersion);

    const VdbMetadata m = readVdbMetadata(path);
    EXPECT_EQ(m.frame, 42);
    EXPECT_EQ(m.fractal.c, f.c);
    EXPECT_EQ(m.fractal.slice, f.slice);
    EXPECT_EQ(m.fractal.formula, Formula::Z3);
    EXPECT_EQ(m.fractal.maxIterations, 12);
    EXPECT_EQ(m.fractal.bailout, 5.0);
    EXPECT_EQ(m.fractal.sliceLeft, f.sliceLeft);
    EXPECT_DOUBLE_EQ(m.fractal.epsilon, 0.5 * v.voxelSize); // the effective ε, world units
    EXPECT_DOUBLE_EQ(m.volume.voxelSize, v.voxelSize);
    EXPECT_EQ(m.volume.band, 3);
    EXPECT_EQ(m.volume.boundsMin, v.boundsMin);
    std::filesystem::remove_all(dir);
}

// Half floats: smaller file, values within half precision (11-bit significand:
// relative 2^-11 = 4.9e-4).
TEST(VdbIo, HalfFloatStorage)
{
    FractalParams f;
    VolumeParams v;
    v.voxelSize = 3.0 / 96;
    const Volume vol = buildVolume(f, v);
    const std::string dir = tempDir("half");
    writeVdb(dir + "/full.vdb", vol, metadataFor(f, v, 1));
    v.halfFloat = true;
    writeVdb(dir + "/half.vdb", vol, metadataFor(f, v, 1));
    EXPECT_LT(std::filesystem::file_size(dir + "/half.vdb"), std::filesystem::file_size(dir + "/full.vdb"));
    const Volume back = readVdb(dir + "/half.vdb");
    auto acc = back.surface->getConstAccessor();
    for (auto it = vol.surface->cbeginValueOn(); it; ++it)
        ASSERT_NEAR(acc.getValue(it.getCoord()), *it, 4.9e-4 * std::fabs(*it) + 1e-7);
    std::filesystem::remove_all(dir);
}

TEST(VdbIo, ErrorsAreIoErrors)
{
    try {
        readVdb("/nonexistent/x.vdb");
        ADD_FAILURE() << "no error";
    } catch (const IoError& e) {
        EXPECT_EQ(std::string(e.what()).rfind("cannot read '/nonexistent/x.vdb': ", 0), 0u) << e.what();
    }
    Volume empty;
    try {
        writeVdb("/tmp/never.vdb", empty, VdbMetadata());
        ADD_FAILURE() << "no error";
    } catch (const IoError& e) {
        EXPECT_EQ(std::string(e.what()), "cannot write '/tmp/never.vdb': the volume has no surface grid");
    }
}
