#pragma once
/// \file mesh_io.h
/// Mesh files: binary little-endian PLY, Wavefront OBJ (text) and binary STL, written
/// through util/atomic_file.h (temporary, checked, renamed), and the completeness test
/// of `hamilton mesh --resume`.
///
/// Each file carries a one-line tag (at most kMaxTagLength printable ASCII characters;
/// `hamilton mesh` writes "hamilton VERSION mesh ID frame N", ID naming the scene and
/// the meshing options): a PLY `comment`, an OBJ `#` line, the start of the STL's
/// 80-byte header.
///
/// | Format | Faces | Per vertex |
/// |---|---|---|
/// | `.ply` | `element face` with `property list uchar int vertex_indices`: triangles, then quads | `x y z` float, `nx ny nz` float (with normals), `iterations` float (when the mesh has them) |
/// | `.obj` | `f` lines, 1-based: triangles, then quads (`f a//a …` with normals) | `v x y z`, `vn` with normals; shortest round-trip decimals |
/// | `.stl` | triangles only: each quad split along its shorter diagonal; the facet normal is the triangle's right-hand normal | — |

#include "mesh/mesh.h"

#include <string>

namespace hamilton::mesh {

enum class MeshFormat { Ply, Obj, Stl };

constexpr size_t kMaxTagLength = 72;

/// The format named by the extension of `path` (.ply, .obj, .stl, any case). Throws
/// ValueError "cannot write 'PATH': meshes are written as .ply, .obj or .stl (got 'EXT')".
MeshFormat meshFormatFor(const std::string& path);

/// Writes `mesh` to `path` in the format of its extension. Throws ValueError (format,
/// tag) and IoError "cannot write 'PATH': REASON" (the system's words on a full disk).
void writeMesh(const std::string& path, const Mesh& mesh, const std::string& tag);

/// The faces a file of `format` holds for `mesh` (STL: two per quad).
size_t fileFaceCount(const Mesh& mesh, MeshFormat format);

/// True when `path` is a whole mesh file written by writeMesh with this tag: PLY, its
/// header's counts give exactly the file's size; STL, 84 + 50 × the triangle count is
/// the size; OBJ, the header's counts match the `v` and `f` lines and the last line is
/// "# end". A missing, cut-short, padded or foreign file is not complete.
bool isMeshFileComplete(const std::string& path, const std::string& tag);

} // namespace hamilton::mesh
