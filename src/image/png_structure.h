#pragma once
/// \file png_structure.h
/// A PNG's chunks checked before a codec reads it. A PNG is an 8-byte signature
/// and chunks, each a 4-byte big-endian length, a 4-byte type, the data and a
/// 4-byte CRC (ISO/IEC 15948, §5); IHDR (13 bytes) comes first, IEND (empty)
/// last, with at least one IDAT between. When OpenImageIO 2.4's PNG reader meets
/// the end of the file inside a chunk, libpng's error path longjmps over a string
/// the reader owns and 31 bytes leak (LeakSanitizer failed the sanitize run on a
/// cut-short PNG): so a file whose chunks do not fit it is refused here instead,
/// and the codec only meets files whose every chunk is whole.

#include <string>

namespace hamilton::image {

/// Why the file at `path`, a PNG by its signature, is not a whole PNG ("chunk IDAT
/// at byte 41 declares 8192 bytes, but the file ends at byte 600"), or "" when it
/// is whole, or when it is not a PNG at all (no PNG signature: its codec says
/// what it is). Reads the chunk headers only, not their data.
std::string pngStructureProblem(const std::string& path);

} // namespace hamilton::image
