#pragma once
/// \file vdb_write.h
/// Internal: the `.vdb` writer behind writeVdb (volume.h), OpenVDB's own file layout
/// written with the leaf buffers of each grid serialised in parallel and the file
/// through one large buffer. The derivation and the figures are in vdb_write.cpp.

#include <openvdb/openvdb.h>

#include <cstddef>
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

/// The half-float bits of the `count` floats at `in`, into `out`: for every float the
/// bits openvdb::math::half(f).bits() gives (Imath's conversion: rounding to nearest
/// even, overflow to infinity, a NaN's sign and top 10 payload bits kept, a quiet bit
/// added only where those are all zero). With `hardware` and a CPU that has F16C
/// (hasF16c) 8 floats at a time by `vcvtps2ph`, whose results are the same but for
/// signalling NaNs (it sets their quiet bit): a group of 8 with a NaN goes through
/// Imath's conversion instead. Without, Imath's conversion for each float.
void floatsToHalf(const float* in, uint16_t* out, size_t count, bool hardware = true);

/// Whether this CPU has the F16C (and AVX) instructions floatsToHalf uses.
bool hasF16c();

/// For tests: `false` makes the writer take its plain C++ paths (no AVX compares, no
/// AVX-512 gather, Imath's half conversion) as on a CPU without those instructions;
/// `true` (the default) uses what the CPU has.
void setSimdForTesting(bool on);

} // namespace hamilton::fractal::detail
