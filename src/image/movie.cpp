#include "image/movie.h"

#include "image/image_io.h"
#include "image/oiio_door.h"
#include "image/sheet.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/input_file.h"
#include "util/interrupt.h"
#include "util/printable.h"
#include "util/process.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <unistd.h>

namespace hamilton::image {

std::string findFfmpeg()
{
    const char* env = std::getenv("PATH");
    std::istringstream dirs(env ? env : "/usr/bin:/bin");
    std::string dir;
    while (std::getline(dirs, dir, ':')) {
        if (dir.empty()) continue;
        const std::string candidate = dir + "/ffmpeg";
        if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    }
    return "";
}

void writeMovie(const std::map<int, std::string>& frames, const std::string& path, double fps, int width, int crf,
                const Interrupter* interrupter)
{
    if (!(fps > 0) || !std::isfinite(fps)) throw ValueError("--fps must be above 0, got " + std::to_string(fps));
    if (width != 0 && width < 16) throw ValueError("--width must be at least 16 pixels, got " + std::to_string(width));
    if (crf < 0 || crf > 51) throw ValueError("--crf must be in [0, 51], got " + std::to_string(crf));
    if (frames.empty()) throw ValueError("a movie needs at least one frame");
    checkOutputTarget(path, OutputKind::Movie);
    const std::string ffmpeg = findFfmpeg();
    if (ffmpeg.empty())
        throw IoError("cannot write " + quotedName(path) +
                      ": ffmpeg is not installed (no ffmpeg on PATH; install the Debian package ffmpeg)");

    oiio::Header first;
    requireRegularFile(frames.begin()->second);  // before anything opens it: a FIFO would block
    if (const std::string failure = oiio::door().readHeader(frames.begin()->second, first); !failure.empty())
        throw IoError("cannot read " + quotedName(frames.begin()->second) + ": " + failure);
    const int w = width > 0 ? width : first.width;
    const int h = std::max(1, int(std::lround(double(w) * first.height / first.width)));
    checkPictureMemory("a " + std::to_string(w) + "x" + std::to_string(h) + " movie picture", w, h, first.width,
                       first.height, "ask for a smaller --width");

    AtomicOutput out(path, OutputKind::Movie);
    const TemporaryFolder pictures(std::filesystem::path(out.temporaryPath()).replace_extension(".frames").string());
    int k = 0;
    for (const auto& entry : frames) {
        checkInterrupt(interrupter);
        char name[32];
        std::snprintf(name, sizeof name, "%06d.png", k++);
        const FloatImage display = displayFrame(entry.second, w, h);
        const std::string picture = (std::filesystem::path(pictures.path()) / name).string();
        try {
            writeImage(display, picture);
        } catch (const IoError& e) {
            // writeImage names the picture in the hidden folder: say the frame instead.
            std::string reason = e.what();
            const std::string prefix = "cannot write " + quotedName(picture) + ": ";
            if (reason.rfind(prefix, 0) == 0) reason.erase(0, prefix.size());
            out.fail("the picture of frame " + std::to_string(entry.first) + " could not be written: " + reason);
        }
    }
    char rate[32];
    std::snprintf(rate, sizeof rate, "%.6g", fps);
    const std::vector<std::string> command = {ffmpeg, "-hide_banner", "-loglevel", "error", "-nostdin", "-y", "-framerate",
                                        rate, "-i", (std::filesystem::path(pictures.path()) / "%06d.png").string(), "-c:v", "libx264", "-crf", std::to_string(crf),
                                        "-pix_fmt", "yuv420p", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-r", rate,
                                        "-movflags", "+faststart", out.temporaryPath()};
    const ProgramResult r = interrupter ? runStoppableProgram(command, *interrupter) : runProgram(command);
    if (r.status != 0) {
        std::string reason = r.err.empty() ? r.out : r.err;
        while (!reason.empty() && (reason.back() == '\n' || reason.back() == '\r')) reason.pop_back();
        out.fail("ffmpeg exited with status " + std::to_string(r.status) + (reason.empty() ? "" : ": " + reason));
    }
    std::error_code ec;
    if (std::filesystem::file_size(out.temporaryPath(), ec) == 0 || ec) out.fail("ffmpeg wrote an empty file");
    out.commit();
}

} // namespace hamilton::image
