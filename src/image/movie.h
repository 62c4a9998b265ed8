#pragma once
/// \file movie.h
/// An H.264 movie of a sequence (`hamilton preview --movie`), assembled by
/// ffmpeg (the Debian package `ffmpeg`, run without a shell): each frame, in
/// frame order, becomes a display picture (sheet.h: displayFrame, sRGB, 8 bits),
/// written as PNG to a hidden folder beside the movie; ffmpeg encodes them with
/// libx264 in yuv420p (what every player plays; odd sizes padded to even) at the
/// given frame rate into the movie's temporary, which is renamed into place only
/// when ffmpeg succeeded and wrote a non-empty file. The PNG folder is removed.

#include <map>
#include <string>

namespace hamilton::image {

/// The ffmpeg executable found on PATH, or "" when there is none.
std::string findFfmpeg();

/// Writes the movie of `frames` (frame number → file) to `path` at `fps` frames
/// per second, `width` pixels wide (0: the first frame's width; height by aspect).
/// Throws IoError "cannot write 'PATH': ffmpeg is not installed (...)" before any
/// work when ffmpeg is missing, IoError with ffmpeg's own message when it fails,
/// ValueError for fps ≤ 0 or a width below 16.
void writeMovie(const std::map<int, std::string>& frames, const std::string& path, double fps, int width);

} // namespace hamilton::image
