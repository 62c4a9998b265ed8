#pragma once
/// \file vdb_check.h
/// Whether a .vdb file on disk is whole, without reading its voxels: what
/// `hamilton render --resume` and `hamilton farm status` ask of every volume a
/// frame should have.

#include <optional>
#include <string>
#include <vector>

namespace hamilton::fractal {

/// Why the VDB file at `path` is not complete, or nullopt when it is: it must
/// open, carry OpenVDB's header, file metadata and a descriptor for every grid,
/// name each grid of `requiredGrids`, and be long enough to hold every grid the
/// descriptors announce (a file cut short by a full disk or a kill fails this).
/// Reads only the header and the descriptors (kilobytes), never the trees.
std::optional<std::string> vdbFileProblem(const std::string& path, const std::vector<std::string>& requiredGrids);

} // namespace hamilton::fractal
