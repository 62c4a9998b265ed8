// Writing and reading .vdb files: grids, classes and metadata survive the round
// trip; half floats round to half precision; errors are IoError.

#include "fractal/volume.h"

#include "util/error.h"
#include "hamilton/version.h"

#include <gtest/gtest.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>

using namespace hamilton;
using namespace hamilton::fractal;

namespace {

/// A fresh directory of its own under the temporary directory (mkdtemp), so that
/// parallel runs of these tests (ctest -j, or two build trees) never share a file.
std::string tempDir(const std::string& name)
{
    std::string pattern = (std::filesystem::temp_directory_path() / ("hamilton_vdb_io_" + name + "_XXXXXX")).string();
    if (!::mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp " + pattern + ": " + std::strerror(errno));
    return pattern;
}

/// `back` is `written` as read back: the same name, class and background, the same
/// active topology (tree structure and active states), and every active value bitwise
/// equal (Blosc is lossless and the grid is stored as float).
void expectSameGrid(const openvdb::FloatGrid& written, const openvdb::FloatGrid& back)
{
    SCOPED_TRACE(written.getName());
    EXPECT_EQ(back.getName(), written.getName());
    EXPECT_EQ(back.getGridClass(), written.getGridClass());
    EXPECT_EQ(back.background(), written.background());
    EXPECT_EQ(back.activeVoxelCount(), written.activeVoxelCount());
    EXPECT_TRUE(back.tree().hasSameTopology(written.tree()));
    auto acc = back.getConstAccessor();
    std::size_t values = 0, inactive = 0, differing = 0;
    for (auto it = written.cbeginValueOn(); it; ++it) {
        ++values;
        if (!acc.isValueOn(it.getCoord())) ++inactive;
        else if (std::memcmp(&acc.getValue(it.getCoord()), &*it, sizeof(float)) != 0) ++differing;
    }
    EXPECT_GT(values, 0u);
    EXPECT_EQ(inactive, 0u);
    EXPECT_EQ(differing, 0u);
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
    BuildOptions options;
    options.orbitTrap = OrbitTrap{}; // every grid writeVdb writes: orbit_trap too
    const Volume vol = buildVolume(f, v, options);
    ASSERT_TRUE(vol.surface && vol.density && vol.iterations && vol.orbitTrap);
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
    ASSERT_TRUE(back.surface && back.density && back.iterations && back.orbitTrap);
    EXPECT_EQ(back.surface->getGridClass(), openvdb::GRID_LEVEL_SET);
    EXPECT_EQ(back.density->getGridClass(), openvdb::GRID_FOG_VOLUME);
    EXPECT_DOUBLE_EQ(back.voxelSize, v.voxelSize);
    EXPECT_EQ(back.indexBounds, vol.indexBounds);
    expectSameGrid(*vol.surface, *back.surface);
    expectSameGrid(*vol.density, *back.density);
    expectSameGrid(*vol.iterations, *back.iterations);
    expectSameGrid(*vol.orbitTrap, *back.orbitTrap);
    // The ranges the renderer colors by travel as metadata (vec2d, exact).
    EXPECT_LT(vol.iterationsRange.low, vol.iterationsRange.high);
    EXPECT_EQ(back.iterationsRange.low, vol.iterationsRange.low);
    EXPECT_EQ(back.iterationsRange.high, vol.iterationsRange.high);
    EXPECT_LT(vol.orbitTrapRange.low, vol.orbitTrapRange.high);
    EXPECT_EQ(back.orbitTrapRange.low, vol.orbitTrapRange.low);
    EXPECT_EQ(back.orbitTrapRange.high, vol.orbitTrapRange.high);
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
    const std::string dir = tempDir("errors");
    const std::string never = dir + "/never.vdb";
    try {
        writeVdb(never, empty, VdbMetadata());
        ADD_FAILURE() << "no error";
    } catch (const IoError& e) {
        EXPECT_EQ(std::string(e.what()), "cannot write '" + never + "': the volume has no surface grid");
    }
    EXPECT_TRUE(std::filesystem::is_empty(dir)); // refused before any file
    std::filesystem::remove_all(dir);
}
