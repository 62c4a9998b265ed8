#pragma once
/// \file volume.h
/// The fractal volume: three OpenVDB grids built from one frame's fractal and volume
/// parameters, and their `.vdb` file I/O.
///
/// Index space: voxel centres sit at integer coordinates, world = index · voxelSize
/// (a linear transform with no offset). The index box holds the voxels whose centres
/// lie in [boundsMin, boundsMax) per axis: i from ceil(min / h) to ceil(max / h) − 1,
/// so [−1.5, 1.5]³ at h = 3/512 is exactly 512³ voxels (index −256..255).
///
/// Grids (all share the transform and the active topology of `surface`):
/// - `surface`: class level set, s = d − ε in world units clamped to ±band · h, the
///   background +band · h, interior tiles and voxels −band · h. The interior tiles
///   are the leaves the build knows to be inside (grid_assembly.cpp): candidates the
///   surface following never reached and evaluated leaves wholly inside.
///   Distance mode: d is the distance estimate ½ |z| ln|z| / |z'| for escaping
///   points and the linearised interior distance |z_N| ln(|z_N| / R) / |z'_N| (≤ 0)
///   for points that never escape. Escape mode (issue 8): s is the linearised
///   distance to the boundary of K_N (ε not subtracted).
/// - `density`: fog volume, 0 outside to 1 inside (tools::sdfToFogVolume).
/// - `iterations`: smooth escape count (julia.h; max_iterations + 1 where a point
///   never escapes), active on the band; inactive voxels of its leaves hold the
///   kernel's value too (the renderer's trilinear gather reads them), background 0.
/// - `orbit_trap` (only with BuildOptions::orbitTrap): the orbit trap distance
///   (julia.h), laid out as `iterations`.
/// The robust ranges of `iterations` and `orbit_trap` (the 2nd and 98th percentiles
/// of the value on the surface: interpolated linearly to each crossing of s = 0 along
/// a lattice edge between two active voxels of a leaf) are kept on the Volume and
/// written as VDB metadata: the default palette range (render/color.h).
/// The builder's passes are outlined in volume.cpp; the culling bound and its safety
/// factor are derived in culling.cpp, the surface following that skips the interior
/// in surface_following.cpp.

#include "core/params.h"
#include "fractal/julia.h"

#include <openvdb/openvdb.h>

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace hamilton {
class Interrupter; // util/interrupt.h
}

namespace hamilton::fractal {

/// What a build did, for benchmarks and tests.
struct BuildStats {
    size_t activeVoxels = 0;      ///< active voxels of `surface`
    size_t leafCount = 0;         ///< leaf nodes (8³) of `surface`
    size_t voxelEvaluations = 0;  ///< kernel evaluations at voxel centres
    size_t blockEvaluations = 0;  ///< kernel evaluations at block centres (the culling tests)
    size_t blocksCulledOutside = 0; ///< blocks (4³ to 32³) the bound proved outside the band
    size_t leavesWhollyInside = 0;  ///< evaluated leaves with every voxel at −band (inside)
    size_t leavesSkippedInside = 0; ///< leaves never evaluated: enclosed by wholly inside leaves
    size_t estimatedBytes = 0;    ///< the memory guard's estimate before the build
    size_t memoryBytes = 0;       ///< memUsage() of the three grids after the build
    double seconds = 0;           ///< wall-clock build time, seconds
};

/// A range of values [low, high]; empty (not known) unless low < high.
struct ValueRange {
    double low = 0, high = 0;
    bool isEmpty() const { return !(low < high); }
};

/// One frame's volume.
struct Volume {
    openvdb::FloatGrid::Ptr surface;    ///< level set, world units
    openvdb::FloatGrid::Ptr density;    ///< fog, 0..1
    openvdb::FloatGrid::Ptr iterations; ///< smooth escape count on the band
    openvdb::FloatGrid::Ptr orbitTrap;  ///< orbit trap distance on the band (null unless asked for)
    ValueRange iterationsRange;         ///< robust range of `iterations` at the surface (file comment)
    ValueRange orbitTrapRange;          ///< the same for `orbit_trap`
    double voxelSize = 0;               ///< world units
    openvdb::CoordBBox indexBounds;     ///< the voxels that were sampled (index space, inclusive)
    BuildStats stats;
};

/// How to build (tests and benchmarks; the defaults are what the tools use).
struct BuildOptions {
    bool dense = false;       ///< evaluate every voxel in the bounds: no culling (reference for tests)
    bool buildDensity = true; ///< also build the `density` grid
    bool buildIterations = true; ///< also build the `iterations` grid
    std::optional<OrbitTrap> orbitTrap; ///< also build the `orbit_trap` grid of this trap
    bool checkMemory = true;  ///< apply the memory guard (estimate vs limit) before building
    /// Asked between blocks and leaves; when it says stop, the build throws
    /// Interrupted (util/interrupt.h). Null: the build runs to the end.
    const Interrupter* interrupter = nullptr;
};

/// The orbit trap a material colors by (normal made unit), or none when its color
/// mode is not orbit_trap.
std::optional<OrbitTrap> orbitTrapFor(const MaterialParams& material);

/// Throws ValueError when the parameters cannot describe a volume: voxel size ≤ 0 or
/// not finite, empty or non-finite bounds, non-finite c or slice, max_iterations < 1,
/// bailout ≤ 1, band < 1, a zero slice-rotation quaternion.
void validate(const FractalParams& fractal, const VolumeParams& volume);

/// The index box of voxels sampled for `volume` (see the file comment); inclusive.
openvdb::CoordBBox indexBoundsFor(const VolumeParams& volume);

/// The memory guard's estimate of the bytes a build of these parameters needs
/// (three grids plus build temporaries), from a coarse probe of the surface area
/// (the heuristic is documented in memory_guard.cpp). Validates the parameters.
size_t estimateVolumeBytes(const FractalParams& fractal, const VolumeParams& volume);

/// The memory limit for builds: volume.memoryLimitGiB when > 0, else half of the
/// physical memory (sysconf). Bytes.
size_t memoryLimitBytes(const VolumeParams& volume);

/// Builds the three grids. Throws ValueError for bad parameters and ResourceError
/// when the estimate exceeds memoryLimitBytes (the message names both, in GiB).
/// TBB-parallel; the result does not depend on the number of threads.
Volume buildVolume(const FractalParams& fractal, const VolumeParams& volume,
                   const BuildOptions& options = {});

/// The faces of the volume's index box that the solid reaches ("x-", "x+", "y-",
/// "y+", "z-", "z+", in that order): faces where a voxel of `surface` on the box's
/// outermost layer is inside (s < 0), so that the set is cut there by
/// volume.bounds. Empty when the box holds the whole surface.
std::vector<std::string> cutFaces(const Volume& volume);

/// A box, world units, that holds the whole set and its surface: |z| ≤ max(2, |c|)
/// holds the filled Julia set of every orbit that does not escape, in any slice;
/// ε (the surface's offset, outside the set) and a voxel are added, and the
/// half-width rounded up to a twentieth.
std::pair<Vec3d, Vec3d> containingBounds(const FractalParams& fractal, const VolumeParams& volume);

/// What a `.vdb` file records besides the grids.
struct VdbMetadata {
    FractalParams fractal;
    VolumeParams volume;
    int frame = 1;
};

/// Writes `surface` and those of density, iterations and orbit_trap that exist and
/// `grids` (bits of 1 << VdbGrid, output.grids) names, with active-mask compression
/// (no Blosc), density, iterations and orbit_trap as half floats (surface too when
/// metadata.volume.halfFloat), and the metadata: creator
/// "hamilton <version>", c, slice, formula, convention, max_iterations (as the scene
/// gives it: POV-Ray's M under "pov"), bailout, epsilon (world
/// units), voxel_size, band, frame, and the non-empty value ranges as vec2d
/// `iterations_range` and `orbit_trap_range`. Atomic (temporary file, then rename).
/// Throws IoError.
void writeVdb(const std::string& path, const Volume& volume, const VdbMetadata& metadata,
              unsigned grids = kAllVdbGrids);

/// Reads a file written by writeVdb (grids by name; a missing `density`,
/// `iterations` or `orbit_trap` grid leaves that pointer null; `surface` is
/// required) and the value ranges (empty when absent). Throws IoError.
Volume readVdb(const std::string& path);

/// Reads the metadata written by writeVdb back into parameters (slice rotation
/// excepted when absent). Throws IoError.
VdbMetadata readVdbMetadata(const std::string& path);

} // namespace hamilton::fractal
