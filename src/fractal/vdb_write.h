#pragma once
/// \file vdb_write.h
/// Internal: the `.vdb` writer behind writeVdb (volume.h), OpenVDB's own file layout
/// written with the leaf buffers of each grid serialised in parallel and the file
/// through one large buffer. The derivation and the figures are in vdb_write.cpp.

#include <openvdb/openvdb.h>

#include <cstdint>
#include <string>
#include <vector>

namespace hamilton::fractal::detail {

/// Writes `grids` and the file metadata `fileMeta` to `path` (created or truncated) as
/// OpenVDB's io::File::write would with compression flags `compression`
/// (openvdb::io::COMPRESS_*): the same bytes, but for the file's random UUID. Throws
/// IoError whose message is the reason alone (the system's words, "No space left on
/// device") when the file cannot be opened or written; openvdb::Exception from OpenVDB.
void writeVdbGrids(const std::string& path, const std::vector<openvdb::FloatGrid::Ptr>& grids,
                   const openvdb::MetaMap& fileMeta, uint32_t compression);

} // namespace hamilton::fractal::detail
