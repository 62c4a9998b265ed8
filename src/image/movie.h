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

namespace hamilton {
class Interrupter;
}

namespace hamilton::image {

/// The ffmpeg executable found on PATH, or "" when there is none.
std::string findFfmpeg();

/// x264's constant rate factor of a movie by default: 18, about visually lossless,
/// so that fine folds and the remaining grain stay detail instead of turning to
/// blotches (x264's own default, 23, gave ~630 kb/s on our 1280×720 sequences).
inline constexpr int kDefaultMovieCrf = 18;

/// Writes the movie of `frames` (frame number → file) to `path` at `fps` frames
/// per second, `width` pixels wide (0: the first frame's width; height by aspect),
/// H.264 at constant rate factor `crf` (0 lossless … 51; lower is better and larger).
/// Throws IoError "cannot write 'PATH': ffmpeg is not installed (...)" before any
/// work when ffmpeg is missing, IoError with ffmpeg's own message when it fails,
/// ValueError for fps ≤ 0, a width below 16 or a crf outside [0, 51].
/// `interrupter` (may be null: never) is asked between frames and while ffmpeg
/// runs: a stop throws Interrupted after ffmpeg has ended (util/process.h:
/// runProgram stops it), with the PNG folder and the movie's temporary removed and
/// nothing at `path`.
void writeMovie(const std::map<int, std::string>& frames, const std::string& path, double fps, int width,
                int crf = kDefaultMovieCrf, const Interrupter* interrupter = nullptr);

} // namespace hamilton::image
