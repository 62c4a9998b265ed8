#pragma once
/// \file mesh.h
/// Polygon meshes of a frame's level set (`hamilton mesh`): the `surface` grid's zero
/// crossing, meshed by OpenVDB's tools::volumeToMesh, in world units times a scale.
///
/// What the mesher gives (checked by tests/mesh/mesh_test.cpp):
/// - Quads, plus triangles where adaptivity > 0 merges cells. The mesh is closed and
///   2-manifold (every edge on exactly two faces, in opposite directions) for a closed
///   set: the band's background (+band·h) surrounds every active voxel. A set that
///   the volume box cuts is closed by meshing a copy clipped to the box with a
///   one-voxel shell of background voxels outside it (closedAtBox in mesh.cpp): a
///   flat cap half a voxel beyond the last sampled voxel centres (docs/DESIGN.md
///   §10.8). meshStats checks it (the classic set is closed at 256³, 512³, 1024³).
/// - Faces wound counter-clockwise seen from outside (right-hand normals point out of
///   the set): OpenVDB winds them the other way (Houdini's convention), so meshVolume
///   reverses every face.
/// - Optional per-vertex normals: the normalised gradient of the trilinear `surface`
///   field (central differences at ±½ voxel, as the renderer's normals), pointing
///   out; where that gradient vanishes, the area-weighted normal of the adjacent faces.
/// - Optional per-vertex `iterations`: the `iterations` grid sampled trilinearly.
/// No OpenVDB type appears here; the meshing lives in mesh.cpp.

#include "core/vec3.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <ostream>
#include <vector>

namespace hamilton::fractal {
struct Volume;
}

namespace hamilton::mesh {

/// An indexed polygon mesh. Coordinates are world units times `scale`.
struct Mesh {
    std::vector<Vec3f> points;
    std::vector<Vec3f> normals;     ///< empty, or one unit vector per point (outward)
    std::vector<float> iterations;  ///< empty, or the smooth escape count per point
    /// Empty, or a color per point: sRGB-encoded 8-bit R, G, B (what PLY's uchar red,
    /// green, blue hold and Blender's importer reads).
    std::vector<std::array<uint8_t, 3>> colors;
    std::vector<std::array<uint32_t, 3>> triangles; ///< counter-clockwise seen from outside
    std::vector<std::array<uint32_t, 4>> quads;     ///< counter-clockwise seen from outside
    double scale = 1;               ///< output units per world unit
};

/// How to mesh.
struct MeshOptions {
    double adaptivity = 0;   ///< volumeToMesh's adaptivity, in [0, 1]; 0: uniform quads
    bool normals = false;    ///< compute per-vertex normals
    bool iterations = true;  ///< sample the `iterations` grid per vertex (when the volume has one)
    double scale = 1;        ///< output units per world unit (> 0)
    double fitSize = 0;      ///< > 0: scale so the largest extent of the mesh's box is this (replaces scale)
};

/// Where the time of meshVolume went (wall-clock seconds).
struct MeshTimes {
    double mesh = 0;       ///< tools::volumeToMesh
    double attributes = 0; ///< orientation, compaction, normals, iterations, scaling
};

/// Meshes the zero crossing of `volume.surface`. Throws ValueError for an adaptivity
/// outside [0, 1] or a scale or fit size that is not finite and positive. TBB-parallel;
/// the result does not depend on the number of threads.
Mesh meshVolume(const fractal::Volume& volume, const MeshOptions& options = {}, MeshTimes* times = nullptr);

/// Topology and geometry of a mesh, for the command's report and for tests.
struct MeshStats {
    size_t points = 0, triangles = 0, quads = 0;
    size_t edges = 0;            ///< distinct undirected edges
    size_t boundaryEdges = 0;    ///< edges on one face
    size_t nonManifoldEdges = 0; ///< edges on three or more faces
    size_t misorientedEdges = 0; ///< edges on two faces that traverse it in the same direction
    double signedVolume = 0;     ///< Σ over triangles (quads split) of det(a, b, c)/6, output units³
    Vec3d boundsMin, boundsMax;  ///< of the points, output units
    /// Closed, 2-manifold and consistently oriented.
    bool isWatertight() const { return boundaryEdges == 0 && nonManifoldEdges == 0 && misorientedEdges == 0; }
};

MeshStats meshStats(const Mesh& mesh);

std::ostream& operator<<(std::ostream& os, const MeshStats& s);

} // namespace hamilton::mesh
