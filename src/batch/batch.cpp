#include "batch/batch.h"

#include "core/validate.h"

#include "util/atomic_file.h"
#include "util/frames.h"
#include "util/interrupt.h"
#include "util/progress.h"
#include "fractal/vdb_check.h"
#include "fractal/volume.h"
#include "hamilton/version.h"
#include "render/frame_checks.h"
#include "render/renderer.h"

#include <OpenImageIO/imageio.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <sys/resource.h>
#include <unistd.h>

namespace hamilton::batch {

namespace {

extern "C" void onStopSignal(int signal)
{
    // The request is polled between frames and, inside a frame, by the volume
    // builder's and renderer's loops (util/interrupt.h).
    if (requestInterrupt(signal) != 0) {
        // A second signal: leave now, without temporaries (async-signal-safe calls only).
        removeAllTemporaries();
        static const char message[] = "\nhamilton: interrupted again; stopped at once\n";
        const ssize_t ignored = ::write(STDERR_FILENO, message, sizeof message - 1);
        (void)ignored;
        ::_exit(130);
    }
}

/// Installs the handlers for the lifetime of a batch and restores the previous ones.
class SignalScope {
public:
    explicit SignalScope(bool enabled) : mEnabled(enabled)
    {
        clearInterrupt();
        if (!mEnabled) return;
        struct sigaction action {};
        action.sa_handler = onStopSignal;
        sigemptyset(&action.sa_mask);
        sigaction(SIGINT, &action, &mPreviousInt);
        sigaction(SIGTERM, &action, &mPreviousTerm);
    }
    ~SignalScope()
    {
        if (!mEnabled) return;
        sigaction(SIGINT, &mPreviousInt, nullptr);
        sigaction(SIGTERM, &mPreviousTerm, nullptr);
    }
    SignalScope(const SignalScope&) = delete;
    SignalScope& operator=(const SignalScope&) = delete;

private:
    bool mEnabled;
    struct sigaction mPreviousInt {};
    struct sigaction mPreviousTerm {};
};

using Clock = std::chrono::steady_clock;

/// CPU seconds of this process so far (all threads, user + system).
double processCpuSeconds()
{
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const auto seconds = [](const timeval& t) { return double(t.tv_sec) + 1e-6 * double(t.tv_usec); };
    return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}
double secondsSince(Clock::time_point start)
{
    return std::chrono::duration<double>(Clock::now() - start).count();
}

/// Removes temporaries that a killed run left beside `path` (".NAME.tmp-PID-N.EXT"
/// whose PID is not alive), so a resumed batch leaves a clean directory.
void removeStaleTemporaries(const std::string& path)
{
    namespace fs = std::filesystem;
    const fs::path target(path);
    const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    const std::string prefix = "." + target.stem().string() + ".tmp-";
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.rfind(prefix, 0) != 0) continue;
        const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
        if (pid > 0 && pid != long(::getpid()) && ::kill(pid_t(pid), 0) == 0) continue; // still being written
        fs::remove(it->path(), ec);
    }
}

} // namespace

int stopRequested() { return interruptSignal(); }

bool isFrameComplete(const std::string& path, const std::string& sceneHash, int frame, const std::string& renderMode)
{
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) return false;
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path);
    if (!in) {
        (void)OIIO::geterror();
        return false;
    }
    const OIIO::ImageSpec spec = in->spec();
    const OIIO::ParamValue* f = spec.find_attribute("hamilton:frame", OIIO::TypeDesc::INT);
    bool complete = f && f->get_int() == frame && spec.get_string_attribute("hamilton:scene_hash") == sceneHash &&
                    spec.get_string_attribute("hamilton:render_mode") == renderMode;
    if (complete) {
        // The pixels must read back: a truncated file has a valid header.
        std::vector<float> pixels(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
        complete = in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data());
        if (!complete) (void)in->geterror();
    }
    in->close();
    return complete;
}

bool isVolumeFileComplete(const std::string& path)
{
    return !fractal::vdbFileProblem(path, {"surface", "density", "iterations"});
}

std::ostream& operator<<(std::ostream& os, const BatchSummary& s)
{
    char buffer[400];
    const double perFrame = s.rendered > 0 ? (s.buildSeconds + s.renderSeconds + s.writeSeconds) / s.rendered : 0;
    std::snprintf(buffer, sizeof buffer,
                  "%d frames (%d rendered, %d skipped) in %.2f s: build %.2f s (%d volumes), render %.2f s, "
                  "write %.2f s; %.3f s per rendered frame",
                  s.frames, s.rendered, s.skipped, s.totalSeconds, s.buildSeconds, s.volumeBuilds, s.renderSeconds,
                  s.writeSeconds, perFrame);
    return os << buffer;
}

BatchSummary renderBatch(const Scene& scene, const BatchOptions& options)
{
    const Clock::time_point batchStart = Clock::now();
    std::ostream& log = options.log ? *options.log : std::cerr;
    const std::vector<int> frames = options.frames.empty() ? defaultFrames(scene) : options.frames;
    const std::string hash = options.sceneHash.empty() ? sceneHash(scene) : options.sceneHash;
    const std::string mode = options.direct ? "direct" : "volume";

    SignalScope signals(options.handleSignals);
    BatchSummary summary;
    summary.frames = int(frames.size());
    std::ostringstream quiet;
    Progress progress(summary.frames, options.progress ? log : quiet, options.interactive);

    std::optional<fractal::Volume> volume;
    std::optional<FrameParams> volumeParams; ///< the parameters `volume` was built from
    render::ExrScratch exrScratch;                   ///< reused by every frame's render::writeExr
    render::Framebuffer fb;                          ///< reused by every frame (no page faults after the first)
    render::SceneCache sceneCache;                   ///< the volume's Embree scene, while the volume holds

    for (int frame : frames) {
        if (interruptSignal()) break;
        const FrameParams params = evaluateFrame(scene, frame);
        const std::string imagePath = expandFramePattern(params.output.image, frame);
        const std::string vdbPath = params.output.vdb.empty() ? "" : expandFramePattern(params.output.vdb, frame);
        progress.beginFrame(frame);
        const Clock::time_point frameStart = Clock::now();

        removeStaleTemporaries(imagePath);
        if (!vdbPath.empty()) removeStaleTemporaries(vdbPath);
        if (options.resume && isFrameComplete(imagePath, hash, frame, mode) &&
            (vdbPath.empty() || isVolumeFileComplete(vdbPath))) {
            ++summary.skipped;
            summary.lastFrame = frame;
            progress.endFrame(0, "complete on disk, skipped");
            continue;
        }

        // Refused before any work: what the loader could not see (frames outside
        // the animation range) and what does not fit in memory.
        validateFrame(scene, params);
        render::checkFrameMemory(params);
        render::checkFrameOutput(imagePath);
        if (!vdbPath.empty()) checkOutputPath(vdbPath);

        // A request to stop (SIGINT, SIGTERM) reaches into the build and the
        // render (util/interrupt.h): the frame is abandoned, its temporaries go.
        try {
            const bool needVolume = !options.direct || !vdbPath.empty();
            // The fog grid is only written, never rendered: build it for --vdb frames only.
            const bool needDensity = !vdbPath.empty();
            if (needVolume && !(volume && volumeParams && isSameVolume(*volumeParams, params) &&
                                (volume->density || !needDensity))) {
                progress.update(0, "build");
                sceneCache.clear(); // free the old grids (and the scene over them) before
                volume.reset();     // building the new ones
                const Clock::time_point start = Clock::now();
                const double cpu = processCpuSeconds();
                fractal::BuildOptions build;
                build.buildDensity = needDensity;
                volume = fractal::buildVolume(params.fractal, params.volume, build);
                summary.buildSeconds += secondsSince(start);
                summary.buildCpuSeconds += processCpuSeconds() - cpu;
                volumeParams = params;
                ++summary.volumeBuilds;
            }

            render::RenderOptions renderOptions;
            renderOptions.direct = options.direct;
            renderOptions.sceneCache = &sceneCache;
            if (options.interactive && options.progress)
                renderOptions.progress = [&](double fraction) { progress.update(fraction, "render"); };
            Clock::time_point start = Clock::now();
            double cpu = processCpuSeconds();
            render::renderFrameInto(fb, params, options.direct ? nullptr : &*volume, renderOptions);
            const double renderSeconds = secondsSince(start);
            summary.renderSeconds += renderSeconds;
            summary.renderCpuSeconds += processCpuSeconds() - cpu;

            start = Clock::now();
            cpu = processCpuSeconds();
            char seconds[32];
            std::snprintf(seconds, sizeof seconds, "%.3f", renderSeconds);
            render::writeExr(imagePath, fb,
                     {{"scene_hash", hash},
                      {"render_mode", mode},
                      {"scene", scene.path},
                      {"creator", std::string("hamilton ") + kVersion},
                      {"render_seconds", seconds}},
                     frame, &exrScratch);
            if (!vdbPath.empty()) fractal::writeVdb(vdbPath, *volume, {params.fractal, params.volume, frame});
            summary.writeSeconds += secondsSince(start);
            summary.writeCpuSeconds += processCpuSeconds() - cpu;
        } catch (const Interrupted&) {
            break;
        }

        ++summary.rendered;
        summary.lastFrame = frame;
        const double frameSeconds = secondsSince(frameStart);
        summary.frameSeconds.emplace_back(frame, frameSeconds);
        progress.endFrame(frameSeconds);
    }
    progress.finish();
    summary.interrupted = interruptSignal() != 0 && summary.rendered + summary.skipped < summary.frames;
    if (interruptSignal()) removeAllTemporaries();
    summary.totalSeconds = secondsSince(batchStart);
    if (options.progress) log << "hamilton: " << summary << "\n";
    return summary;
}

} // namespace hamilton::batch
