#pragma once
/// \file input_file.h
/// Whether a name given as an input is a regular file, asked with stat() before
/// anything opens it: opening a FIFO for reading blocks until a writer comes, so
/// `diff fifo.exr ok.exr` or a VDB path that is a named pipe would hang.

#include <optional>
#include <string>

namespace hamilton {

/// What the entry at `path` is when it is there but is not a regular file (after
/// following symbolic links), as the end of a message: "is a FIFO (named pipe), not
/// a regular file", "is a directory, not a regular file", and so on. nullopt for a
/// regular file and for a name with nothing there (the caller's own "no such file").
/// Never opens the file, so it never blocks.
std::optional<std::string> notRegularFile(const std::string& path);

/// Throws IoError "cannot read 'PATH': is a FIFO (named pipe), not a regular file"
/// (or "...: no such file") unless `path` is a regular file.
void requireRegularFile(const std::string& path);

} // namespace hamilton
