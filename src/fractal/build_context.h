#pragma once
/// \file build_context.h
/// Internal to the volume builder (volume.cpp): what its passes share, the
/// parameters of one build in the form the passes use them (BuildContext) and the
/// lattice of 8³ leaves over the index box (LeafLattice).

#include "core/params.h"
#include "fractal/julia_batch.h"
#include "fractal/volume.h"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace hamilton::fractal::detail {

using LeafT = openvdb::FloatTree::LeafNodeType;

/// Bytes of one leaf node of a float tree (the node, and its value buffer on the heap).
inline constexpr size_t kLeafBytes = sizeof(LeafT) + LeafT::SIZE * sizeof(float);

struct SurfaceSamples; // leaf_evaluation.h

/// Everything a block task needs, fixed for the build.
struct BuildContext {
    FractalParams fractal;
    KernelParams<float> kernelF;
    KernelParams<double> kernelD;
    bool useDouble = false;
    double h = 0;           ///< voxel size, world units
    double epsilon = 0;     ///< surface offset, world units (0 in escape mode)
    float epsilonF = 0;
    double band = 0;        ///< band · h, world units
    float bandF = 0;
    openvdb::CoordBBox box; ///< sampled voxels, inclusive
    bool dense = false;
    bool buildIterations = true;
    bool buildOrbitTrap = false; ///< the kernels have the trap set (BuildOptions::orbitTrap)
    size_t leafLimit = 0;   ///< the memory guard's leaf budget
    std::atomic<size_t>* leafCount = nullptr;
    SurfaceSamples* samples = nullptr; ///< where evaluated leaves add their surface crossings
    const Interrupter* interrupter = nullptr; ///< BuildOptions::interrupter
};

/// The context of a build of these (validated) parameters: kernels, voxel size, ε,
/// band and index box; the options and the leaf budget are left at their defaults.
BuildContext makeContext(const FractalParams& fractal, const VolumeParams& volume);

/// Counters of one task, summed in a fixed order.
struct TaskStats {
    size_t voxelEvaluations = 0;
    size_t blockEvaluations = 0;
    size_t culledOutside = 0;
};

/// The lattice of leaves over the index box: one state byte per leaf.
struct LeafLattice {
    enum : uint8_t { Culled = 0, Candidate = 1, Visited = 2, Seed = 3 };
    openvdb::Coord origin; ///< index of the first leaf (multiple of 8)
    int nx = 0, ny = 0, nz = 0;
    std::vector<uint8_t> state;

    /// The leaves that cover `box` (index space, inclusive), every one Culled.
    explicit LeafLattice(const openvdb::CoordBBox& box);

    /// The state index of the leaf at lattice position (i, j, k).
    size_t index(int i, int j, int k) const { return (size_t(i) * ny + j) * nz + k; }
    /// The lattice position (i, j, k) of the leaf at `index`.
    openvdb::Coord position(size_t index) const
    {
        return openvdb::Coord(int(index / (size_t(ny) * nz)), int((index / nz) % ny), int(index % nz));
    }
    /// Is (i, j, k) a position of the lattice?
    bool contains(int i, int j, int k) const
    {
        return i >= 0 && j >= 0 && k >= 0 && i < nx && j < ny && k < nz;
    }
    /// The index-space origin of the leaf at lattice position (i, j, k).
    openvdb::Coord leafOrigin(int i, int j, int k) const { return origin.offsetBy(8 * i, 8 * j, 8 * k); }
};

} // namespace hamilton::fractal::detail
