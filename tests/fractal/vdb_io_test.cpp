// Writing and reading .vdb files: grids, classes and metadata survive the round
// trip (surface bitwise, the half-float grids as the nearest half); only the grids
// asked are written; half floats round to half precision; errors are IoError.

#include "fractal/vdb_check.h"
#include "fractal/volume.h"

#include "util/error.h"
#include "hamilton/version.h"

#include <gtest/gtest.h>
#include <openvdb/io/File.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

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

/// How writeVdb stores a grid's values: as float, or rounded to the nearest half
/// float (OpenVDB's saveFloatAsHalf, Imath's round to nearest even): density,
/// iterations and orbit_trap always, surface with volume.half_float.
enum class Storage { Float, Half };

float stored(float v, Storage storage) { return storage == Storage::Float ? v : float(openvdb::math::half(v)); }

/// `back` is `written` as read back: the same name, class and background, the same
/// active topology (tree structure and active states), and every value of every
/// leaf (active or not: the renderer's gather reads the inactive ones of
/// iterations) and every active tile bitwise the stored value of the written one
/// (the active-mask compression is lossless; Storage says what rounding there is).
void expectSameGrid(const openvdb::FloatGrid& written, const openvdb::FloatGrid& back,
                    Storage storage = Storage::Float)
{
    SCOPED_TRACE(written.getName());
    EXPECT_EQ(back.getName(), written.getName());
    EXPECT_EQ(back.getGridClass(), written.getGridClass());
    EXPECT_EQ(back.background(), stored(written.background(), storage));
    EXPECT_EQ(back.activeVoxelCount(), written.activeVoxelCount());
    EXPECT_TRUE(back.tree().hasSameTopology(written.tree()));
    auto acc = back.getConstAccessor();
    std::size_t values = 0, inactive = 0, differing = 0;
    for (auto it = written.cbeginValueOn(); it; ++it) {
        ++values;
        const float expected = stored(*it, storage);
        if (!acc.isValueOn(it.getCoord())) ++inactive;
        else if (std::memcmp(&acc.getValue(it.getCoord()), &expected, sizeof(float)) != 0) ++differing;
    }
    EXPECT_GT(values, 0u);
    EXPECT_EQ(inactive, 0u);
    EXPECT_EQ(differing, 0u);
    std::size_t leafValues = 0, leafDiffering = 0, missingLeaves = 0;
    for (auto leaf = written.tree().cbeginLeaf(); leaf; ++leaf) {
        const auto* other = back.tree().probeConstLeaf(leaf->origin());
        if (!other) {
            ++missingLeaves;
            continue;
        }
        for (openvdb::Index i = 0; i < leaf->SIZE; ++i) {
            ++leafValues;
            const float expected = stored(leaf->getValue(i), storage);
            if (std::memcmp(&other->getValue(i), &expected, sizeof(float)) != 0) ++leafDiffering;
        }
    }
    EXPECT_GT(leafValues, 0u);
    EXPECT_EQ(missingLeaves, 0u);
    EXPECT_EQ(leafDiffering, 0u);
}

/// The names of the grids in the file at `path`, sorted (io::File lists them so).
std::vector<std::string> gridNames(const std::string& path)
{
    openvdb::io::File file(path);
    file.open();
    std::vector<std::string> names;
    for (auto it = file.beginName(); it != file.endName(); ++it) names.push_back(it.gridName());
    file.close();
    std::sort(names.begin(), names.end());
    return names;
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
    // surface as float: bitwise, so its zero crossing is the build's; the others as
    // half floats, each the nearest half of its float (relative 2^-11 and less).
    expectSameGrid(*vol.surface, *back.surface);
    expectSameGrid(*vol.density, *back.density, Storage::Half);
    expectSameGrid(*vol.iterations, *back.iterations, Storage::Half);
    expectSameGrid(*vol.orbitTrap, *back.orbitTrap, Storage::Half);
    EXPECT_EQ(gridNames(path), (std::vector<std::string>{"density", "iterations", "orbit_trap", "surface"}));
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

TEST(VdbIo, MetadataSaysTheConvention)
{
    // Under "pov", max_iterations is POV-Ray's M (N = M − 1): without the convention
    // the file would say one more iteration than was made.
    FractalParams f;
    f.convention = Convention::Pov;
    f.maxIterations = 6;
    VolumeParams v;
    v.voxelSize = 3.0 / 32;
    const Volume vol = buildVolume(f, v);
    const std::string dir = tempDir("convention");
    writeVdb(dir + "/pov.vdb", vol, metadataFor(f, v, 1));
    const VdbMetadata m = readVdbMetadata(dir + "/pov.vdb");
    EXPECT_EQ(m.fractal.convention, Convention::Pov);
    EXPECT_EQ(m.fractal.maxIterations, 6);
    f.convention = Convention::Hamilton;
    writeVdb(dir + "/hamilton.vdb", buildVolume(f, v), metadataFor(f, v, 1));
    EXPECT_EQ(readVdbMetadata(dir + "/hamilton.vdb").fractal.convention, Convention::Hamilton);
    std::filesystem::remove_all(dir);
}

TEST(VdbIo, MetadataKeepsAlgebraPowerAndExponent)
{
    // The parameters of issue 26's formulas travel with the volume: the algebra, and
    // the formula's own parameter (zn's power, pwr's complex exponent), exactly.
    VolumeParams v;
    v.voxelSize = 3.0 / 32;
    const std::string dir = tempDir("formula_meta");
    FractalParams pwr;
    pwr.algebra = Algebra::Hypercomplex;
    pwr.formula = Formula::Pwr;
    pwr.exponent[0] = 2.5;
    pwr.exponent[1] = -0.375;
    pwr.c = Quatd(0.3, 0.2, 0.1, 0.05);
    writeVdb(dir + "/pwr.vdb", buildVolume(pwr, v), metadataFor(pwr, v, 1));
    const VdbMetadata a = readVdbMetadata(dir + "/pwr.vdb");
    EXPECT_EQ(a.fractal.algebra, Algebra::Hypercomplex);
    EXPECT_EQ(a.fractal.formula, Formula::Pwr);
    EXPECT_EQ(a.fractal.exponent[0], 2.5);
    EXPECT_EQ(a.fractal.exponent[1], -0.375);
    FractalParams zn;
    zn.formula = Formula::Zn;
    zn.power = 5.5;
    writeVdb(dir + "/zn.vdb", buildVolume(zn, v), metadataFor(zn, v, 1));
    const VdbMetadata b = readVdbMetadata(dir + "/zn.vdb");
    EXPECT_EQ(b.fractal.algebra, Algebra::Quaternion);
    EXPECT_EQ(b.fractal.formula, Formula::Zn);
    EXPECT_EQ(b.fractal.power, 5.5);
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
    // Each value is the nearest half of its float, so no voxel changes side of the
    // surface (a value under half's smallest subnormal, 2^-24, would round to ±0).
    expectSameGrid(*vol.surface, *back.surface, Storage::Half);
    size_t sideChanged = 0;
    for (auto it = vol.surface->cbeginValueOn(); it; ++it)
        if (std::fabs(*it) >= 0x1p-24f && (acc.getValue(it.getCoord()) < 0) != (*it < 0)) ++sideChanged;
    EXPECT_EQ(sideChanged, 0u);
    std::filesystem::remove_all(dir);
}

// output.grids: the file holds surface and the grids asked, no other; the
// completeness check finds the ones written and misses the one left out.
TEST(VdbIo, WritesOnlyTheGridsAsked)
{
    FractalParams f;
    VolumeParams v;
    v.voxelSize = 3.0 / 64;
    const Volume vol = buildVolume(f, v);
    ASSERT_TRUE(vol.surface && vol.density && vol.iterations);
    const std::string dir = tempDir("grids");
    const std::string path = dir + "/a.vdb";
    writeVdb(path, vol, metadataFor(f, v, 1), 1u << int(VdbGrid::Density));
    EXPECT_EQ(gridNames(path), (std::vector<std::string>{"density", "surface"}));
    const Volume back = readVdb(path);
    ASSERT_TRUE(back.surface && back.density);
    EXPECT_EQ(back.iterations, nullptr);
    expectSameGrid(*vol.surface, *back.surface);
    expectSameGrid(*vol.density, *back.density, Storage::Half);
    EXPECT_EQ(vdbFileProblem(path, {"surface", "density"}), std::nullopt);
    EXPECT_NE(vdbFileProblem(path, {"surface", "density", "iterations"}), std::nullopt);
    // surface is written whatever the mask says (every reader needs it).
    writeVdb(path, vol, metadataFor(f, v, 1), 0u);
    EXPECT_EQ(gridNames(path), (std::vector<std::string>{"surface"}));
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
