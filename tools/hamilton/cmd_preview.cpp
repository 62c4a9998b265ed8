// hamilton preview PATTERN [--sheet FILE.png] [--movie FILE.mp4] [--columns N] [--width W]
//                          [--fps N | --scene SCENE]
// Looks at a sequence: a contact sheet (image/sheet.h) and an H.264 movie
// (image/movie.h) of its frames, EXR or PNG, found as `hamilton diff` finds them.

#include "commands.h"

#include "core/scene.h"
#include "image/movie.h"
#include "image/sequence.h"
#include "image/sheet.h"
#include "util/error.h"
#include "util/interrupt.h"
#include "util/printable.h"

#include "arguments.h"

#include <iostream>

namespace hamilton::cli {

int runPreview(int argc, char** argv)
{
    std::string input, sheet, movie, scenePath;
    int columns = 0, width = 0, crf = image::kDefaultMovieCrf;
    double fps = 0;
    CLI::App app("Look at a sequence of frames (EXR or PNG; a pattern such as out/frame.####.exr, or a folder): "
                 "a contact sheet labelled with frame numbers, an H.264 movie (ffmpeg).",
                 "hamilton preview");
    app.add_option("PATTERN", input, "frame pattern (# per digit or %04d) or folder of numbered images")->required();
    app.add_option("--sheet", sheet, "write a contact sheet to this image file (.png, .jpg, ...)");
    app.add_option("--movie", movie, "write an H.264 movie to this file (.mp4, .mov, .mkv); needs ffmpeg");
    app.add_option("--columns", columns, "contact sheet: tiles per row (default: about the square root of the count)")
        ->check(CLI::Range(1, 1000));
    app.add_option("--width", width,
                   "contact sheet: tile width in pixels (default 256); movie: picture width (default the frames')")
        ->check(CLI::Range(16, 65536));
    auto* fpsOption = app.add_option("--fps", fps, "movie: frames per second (default: --scene's animation.fps, else 24)")
                          ->check(CLI::Range(0.01, 1000.0));
    app.add_option("--crf", crf,
                   "movie: H.264 quality, x264's constant rate factor: 0 lossless ... 51, lower is better and larger "
                   "(default " + std::to_string(image::kDefaultMovieCrf) + ", about visually lossless)")
        ->check(CLI::Range(0, 51));
    app.add_option("--scene", scenePath, "movie: read the frame rate from this scene's animation.fps")
        ->excludes(fpsOption);
    if (auto code = parseArguments(app, argc, argv, "preview")) return *code;
    if (sheet.empty() && movie.empty())
        throw ValueError("preview: nothing to write; give --sheet FILE.png and/or --movie FILE.mp4");

    // Refused before any work: no ffmpeg for a movie, a scene that does not load.
    if (!movie.empty() && image::findFfmpeg().empty())
        throw IoError("cannot write " + quotedName(movie) +
                      ": ffmpeg is not installed (no ffmpeg on PATH; install the Debian package ffmpeg)");
    if (!movie.empty() && fps == 0) fps = scenePath.empty() ? 24.0 : loadScene(scenePath).animation.fps;

    const image::InputKind kind = image::kindOf(input);
    if (kind == image::InputKind::File)
        throw ValueError("preview: " + quotedName(input) + " is neither a frame pattern (# or %04d) nor a folder");
    const std::map<int, std::string> frames = image::listFrames(input, kind);
    // SIGINT and SIGTERM stop the work as they stop a render batch: the output being
    // written is abandoned (its temporary, and the movie's PNG folder, removed; ffmpeg
    // stopped and waited for), and the command says so and exits 130.
    const StopSignals stopSignals;
    const SignalInterrupter signals;
    const std::string* current = &sheet;
    try {
        if (!sheet.empty()) {
            const image::SheetLayout l =
                image::writeContactSheet(frames, sheet, columns, width > 0 ? width : 256, &signals);
            std::cerr << "hamilton: wrote " << printable(sheet) << " (" << frames.size() << " frames, " << l.columns << "x"
                      << l.rows << " tiles of " << l.tileWidth << "x" << l.tileHeight << ", " << l.width << "x"
                      << l.height << " pixels)\n";
        }
        current = &movie;
        if (!movie.empty()) {
            image::writeMovie(frames, movie, fps, width, crf, &signals);
            std::cerr << "hamilton: wrote " << printable(movie) << " (" << frames.size() << " frames at " << fps
                      << " fps, H.264 crf " << crf << ")\n";
        }
    } catch (const Interrupted&) {
        std::cerr << "hamilton: interrupted; " << quotedName(*current) << " not written, temporary files removed. Run again with:\n  "
                  << commandLine(argc, argv) << "\n";
        return 130;
    }
    return 0;
}

} // namespace hamilton::cli
