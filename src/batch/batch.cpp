#include "batch/batch.h"

#include "core/validate.h"

#include "util/atomic_file.h"
#include "util/frames.h"
#include "util/interrupt.h"
#include "util/parallel.h"
#include "util/process.h"
#include "util/progress.h"
#include "fractal/vdb_check.h"
#include "fractal/volume.h"
#include "hamilton/version.h"
#include "image/encode.h"
#include "image/frame_file.h"
#include "render/frame_checks.h"
#include "render/renderer.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <sys/resource.h>
#include <thread>
#include <utility>
#include <unistd.h>

namespace hamilton::batch {

namespace {

using Clock = std::chrono::steady_clock;

/// CPU seconds of this process so far (all threads, user + system).
double processCpuSeconds()
{
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const auto seconds = [](const timeval& t) { return double(t.tv_sec) + 1e-6 * double(t.tv_usec); };
    return seconds(usage.ru_utime) + seconds(usage.ru_stime);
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

/// The beauty planes of `fb` (R, G, B, A) for image::writeBeauty.
image::Beauty beautyOf(const render::Framebuffer& fb)
{
    image::Beauty b;
    b.width = fb.width;
    b.height = fb.height;
    for (int c = 0; c < 4; ++c) b.planes[std::size_t(c)] = fb.planes[std::size_t(c)].data();
    return b;
}

/// How a frame's non-EXR files are encoded (output.view, render.background).
image::BeautySettings beautySettings(const FrameParams& params,
                                     const std::vector<std::pair<std::string, std::string>>& attributes, int width)
{
    image::BeautySettings b;
    b.background = {float(params.render.background.x), float(params.render.background.y),
                    float(params.render.background.z)};
    b.view = params.output.view == ViewTransform::Filmic ? image::View::Filmic : image::View::Standard;
    b.width = width;
    for (const auto& [key, value] : attributes) b.attributes.emplace_back("hamilton:" + key, value);
    return b;
}

/// A frame whose image files are being written on a thread of their own while the
/// next frame's volume builds (BatchOptions::overlapWrites). The frame counts as
/// rendered only once finish() has returned: a failed write throws there.
class PendingWrite {
public:
    PendingWrite() = default;
    PendingWrite(const PendingWrite&) = delete;
    PendingWrite& operator=(const PendingWrite&) = delete;
    ~PendingWrite() { wait(); } // an exception left the batch: the write ends, its error with it

    bool isActive() const { return mThread.joinable() || mActive; }
    int frame() const { return mFrame; }
    /// Whether the writer makes (one of) these files, so that another frame must wait
    /// for it before it touches them.
    bool writes(const std::vector<std::string>& paths) const
    {
        for (const std::string& p : paths)
            if (!p.empty() && std::find(mPaths.begin(), mPaths.end(), p) != mPaths.end()) return true;
        return false;
    }

    /// Runs `write` on a new thread (or here, when `overlap` is false).
    void start(int frame, std::vector<std::string> paths, Clock::time_point frameStart, std::function<void()> write,
               bool overlap)
    {
        mFrame = frame;
        mPaths = std::move(paths);
        mFrameStart = frameStart;
        mActive = true;
        mError = nullptr;
        const auto run = [this, write = std::move(write)] {
            const Clock::time_point start = Clock::now();
            try {
                write();
            } catch (...) {
                mError = std::current_exception();
            }
            mSeconds = secondsSince(start);
        };
        if (overlap) mThread = std::thread(run);
        else run();
    }

    /// Waits for the write; rethrows its error. Returns the write's wall-clock seconds
    /// and sets `frameStart` to when its frame began.
    double finish(Clock::time_point& frameStart)
    {
        wait();
        mActive = false;
        frameStart = mFrameStart;
        if (mError) std::rethrow_exception(std::exchange(mError, nullptr));
        return mSeconds;
    }

private:
    void wait()
    {
        if (mThread.joinable()) mThread.join();
    }

    std::thread mThread;
    bool mActive = false;
    int mFrame = 0;
    std::vector<std::string> mPaths;
    Clock::time_point mFrameStart;
    double mSeconds = 0;
    std::exception_ptr mError;
};

} // namespace

int stopRequested() { return interruptSignal(); }

bool isFrameComplete(const std::string& path, const std::string& sceneHash, int frame, const std::string& renderMode)
{
    const image::FrameStamp stamp = image::readFrameStamp(path);
    return stamp.readable && stamp.frame == frame && stamp.sceneHash == sceneHash && stamp.renderMode == renderMode &&
           (stamp.preview.empty() || isPreviewComplete(stamp.preview));
}

bool isPreviewComplete(const std::string& path) { return image::readFrameStamp(path).readable; }

bool isVolumeFileComplete(const std::string& path)
{
    return !fractal::vdbFileProblem(path, {"surface", "density", "iterations"});
}

std::ostream& operator<<(std::ostream& os, const BatchSummary& s)
{
    // Per rendered frame: the frames' own times (each from its start, or the previous
    // frame's end when its build overlapped that frame's write, to its last file),
    // which add up to the wall time of the rendered frames.
    double frameSeconds = 0;
    for (const auto& f : s.frameSeconds) frameSeconds += f.second;
    char buffer[400];
    const double perFrame = s.rendered > 0 ? frameSeconds / s.rendered : 0;
    std::snprintf(buffer, sizeof buffer,
                  "%d frames (%d rendered, %d skipped) in %.2f s: build %.2f s (%d volumes), render %.2f s, "
                  "write %.2f s; %.3f s per rendered frame",
                  s.frames, s.rendered, s.skipped, s.totalSeconds, s.buildSeconds, s.volumeBuilds, s.renderSeconds,
                  s.writeSeconds, perFrame);
    return os << buffer;
}

namespace {

/// hamilton:render_seconds is written right-aligned in this many characters, so that
/// a streamed frame's header holds its place until the render's end.
constexpr int kRenderSecondsWidth = 12;

/// Whether a frame reads or writes the `iterations` grid: palette colouring reads
/// it at the hits, an EXR (`layered`) with the iterations layer stores it, and a --vdb frame
/// (`withVdb`) writes it. Otherwise the build skips it (its leaves, their copies
/// and their surface samples: 13 % of the RGBA + Z sweep frame's build) and nothing
/// written changes.
bool needsIterationsGrid(const FrameParams& params, bool layered, bool withVdb)
{
    if (withVdb || params.material.colorMode == ColorMode::Palette) return true;
    return layered && ((params.output.layers >> unsigned(ExrLayer::Iterations)) & 1u);
}

} // namespace

BatchSummary renderBatch(const Scene& scene, const BatchOptions& options)
{
    const Clock::time_point batchStart = Clock::now();
    std::ostream& log = options.log ? *options.log : std::cerr;
    const std::vector<int> frames = options.frames.empty() ? defaultFrames(scene) : options.frames;
    const std::string hash = options.sceneHash.empty() ? sceneHash(scene) : options.sceneHash;
    const std::string mode = options.direct ? "direct" : "volume";
    // One thread (--threads 1) means one: the batch's own thread writes.
    const bool overlap = options.overlapWrites && threadCount() > 1;

    const StopSignals signals(options.handleSignals);
    BatchSummary summary;
    summary.frames = int(frames.size());
    std::ostringstream quiet;
    Progress progress(summary.frames, options.progress ? log : quiet, options.interactive);

    std::optional<fractal::Volume> volume;
    std::optional<FrameParams> volumeParams; ///< the parameters `volume` was built from
    render::ExrScratch exrScratch;                   ///< reused by every frame's render::writeExr
    render::Framebuffer fb;                          ///< reused by every frame (no page faults after the first)
    render::SceneCache sceneCache;                   ///< the volume's Embree scene, while the volume holds
    // The frame being written (reading fb and exrScratch) while the next one builds;
    // declared after them, so that its destructor waits for the writer first.
    PendingWrite pending;
    Clock::time_point lastFrameEnd = batchStart;

    // The pending frame's files are complete: it counts as rendered and gets its line.
    // Throws the write's error. `current` (0: none) is the frame whose line was held
    // back while the write ran; it is begun again.
    const auto finishPending = [&](int current) {
        if (!pending.isActive()) return;
        const double cpu = processCpuSeconds();
        Clock::time_point frameStart;
        const int frame = pending.frame();
        summary.writeSeconds += pending.finish(frameStart);
        summary.writeCpuSeconds += processCpuSeconds() - cpu;
        ++summary.rendered;
        summary.lastFrame = frame;
        const Clock::time_point end = Clock::now();
        const double frameSeconds =
            std::chrono::duration<double>(end - std::max(frameStart, lastFrameEnd)).count();
        lastFrameEnd = end;
        summary.frameSeconds.emplace_back(frame, frameSeconds);
        if (current != 0) progress.beginFrame(frame); // the line names the written frame
        progress.endFrame(frameSeconds);
        if (current != 0) progress.beginFrame(current);
    };

    try {
        for (int frame : frames) {
            if (interruptSignal()) break;
            const FrameParams params = evaluateFrame(scene, frame);
            const std::string imagePath = expandFramePattern(params.output.image, frame);
            const std::string vdbPath = params.output.vdb.empty() ? "" : expandFramePattern(params.output.vdb, frame);
            const std::string previewPath =
                params.output.preview.empty() ? "" : expandFramePattern(params.output.preview, frame);
            // A writer still at work on one of this frame's files finishes first.
            if (pending.writes({imagePath, vdbPath, previewPath})) finishPending(0);
            if (!pending.isActive()) progress.beginFrame(frame);
            const Clock::time_point frameStart = Clock::now();

            removeStaleTemporaries(imagePath);
            if (!vdbPath.empty()) removeStaleTemporaries(vdbPath);
            if (!previewPath.empty()) removeStaleTemporaries(previewPath);
            if (options.resume && isFrameComplete(imagePath, hash, frame, mode) &&
                (vdbPath.empty() || isVolumeFileComplete(vdbPath)) &&
                (previewPath.empty() || isPreviewComplete(previewPath))) {
                finishPending(frame);
                ++summary.skipped;
                summary.lastFrame = frame;
                lastFrameEnd = Clock::now();
                progress.endFrame(0, "complete on disk, skipped");
                continue;
            }

            // Refused before any work: what the loader could not see (frames outside
            // the animation range) and what does not fit in memory.
            validateFrame(scene, params);
            // The image's format, asked of OpenImageIO once for the frame.
            const image::FrameFormat format =
                render::checkFrameOutput(imagePath, params.render.width, params.render.height);
            const bool layered = format.encoding == image::Encoding::Layers;
            if (!previewPath.empty())
                render::checkFrameOutput(previewPath, params.render.width, params.render.height);
            if (!vdbPath.empty()) checkOutputPath(vdbPath);
            // An EXR with nothing else to make from the whole frame (no preview, no
            // adaptive rounds) is streamed: each band of rows goes to the file as
            // soon as it is rendered, so the frame never needs 60 bytes a pixel of
            // memory (DESIGN.md section 7). Its render time is known at the end.
            const bool streamed = render::isStreamedFrame(params, format, !previewPath.empty());
            render::checkFrameMemory(params, streamed);

            // A request to stop (SIGINT, SIGTERM) reaches into the build and the
            // render (util/interrupt.h): the frame is abandoned, its temporaries go.
            try {
                const bool needVolume = !options.direct || !vdbPath.empty();
                // The fog grid is only written, never rendered: build it for --vdb frames only.
                const bool needDensity = !vdbPath.empty();
                const bool needIterations = needsIterationsGrid(params, layered, !vdbPath.empty());
                if (needVolume && !(volume && volumeParams && isSameVolume(*volumeParams, params) &&
                                    (volume->density || !needDensity) && (volume->iterations || !needIterations))) {
                    if (!pending.isActive()) progress.update(0, "build");
                    sceneCache.clear(); // free the old grids (and the scene over them) before
                    volume.reset();     // building the new ones
                    const Clock::time_point start = Clock::now();
                    const double cpu = processCpuSeconds();
                    fractal::BuildOptions build;
                    build.buildDensity = needDensity;
                    build.buildIterations = needIterations;
                    build.orbitTrap = fractal::orbitTrapFor(params.material); // the orbit_trap grid, when coloured by it
                    volume = fractal::buildVolume(params.fractal, params.volume, build);
                    summary.buildSeconds += secondsSince(start);
                    summary.buildCpuSeconds += processCpuSeconds() - cpu;
                    volumeParams = params;
                    ++summary.volumeBuilds;
                }
                // The previous frame's write ends before this frame renders into fb.
                finishPending(frame);

                render::RenderOptions renderOptions;
                renderOptions.direct = options.direct;
                renderOptions.sceneCache = &sceneCache;
                if (options.interactive && options.progress)
                    renderOptions.progress = [&](double fraction) { progress.update(fraction, "render"); };
                std::vector<std::pair<std::string, std::string>> attributes = {
                    {"scene_hash", hash},
                    {"render_mode", mode},
                    {"scene", scene.path},
                    {"creator", std::string("hamilton ") + kVersion}};
                if (!previewPath.empty())
                    attributes.emplace_back("preview",
                                            std::filesystem::absolute(previewPath).lexically_normal().string());
                std::shared_ptr<render::ExrStream> exr;
                if (streamed)
                    exr = std::make_shared<render::ExrStream>(imagePath, params.render.width, params.render.height,
                                                              params.output, attributes, frame,
                                                              std::vector<std::pair<std::string, int>>{
                                                                  {"render_seconds", kRenderSecondsWidth}},
                                                              &exrScratch);
                Clock::time_point start = Clock::now();
                double cpu = processCpuSeconds();
                double bandWriteSeconds = 0, bandWriteCpu = 0;
                const fractal::Volume* renderVolume = options.direct ? nullptr : &*volume;
                if (streamed) {
                    render::renderFrameBands(fb, render::kStreamBandRows, params, renderVolume, renderOptions,
                                             [&](const render::Framebuffer& band, int y0) {
                                                 const Clock::time_point w0 = Clock::now();
                                                 const double c0 = processCpuSeconds();
                                                 exr->write(band, y0);
                                                 bandWriteSeconds += secondsSince(w0);
                                                 bandWriteCpu += processCpuSeconds() - c0;
                                             });
                } else {
                    render::renderFrameInto(fb, params, renderVolume, renderOptions);
                }
                const double renderSeconds = secondsSince(start) - bandWriteSeconds;
                summary.renderSeconds += renderSeconds;
                summary.renderCpuSeconds += processCpuSeconds() - cpu - bandWriteCpu;
                summary.writeSeconds += bandWriteSeconds;
                summary.writeCpuSeconds += bandWriteCpu;

                char seconds[32];
                std::snprintf(seconds, sizeof seconds, "%*.3f", kRenderSecondsWidth, renderSeconds);
                const std::pair<std::string, std::string> renderTime{"render_seconds", seconds};
                if (!streamed) attributes.push_back(renderTime);
                // The VDB is written here, before the next frame frees this volume (an
                // overlapped VDB write would hold two volumes at once).
                if (!vdbPath.empty()) {
                    start = Clock::now();
                    cpu = processCpuSeconds();
                    fractal::writeVdb(vdbPath, *volume, {params.fractal, params.volume, frame});
                    summary.writeSeconds += secondsSince(start);
                    summary.writeCpuSeconds += processCpuSeconds() - cpu;
                }
                // The pictures read fb (and exrScratch) only: they are written while the
                // next frame's volume builds, unless this is the last frame or the next
                // frame reuses this volume (nothing to overlap with).
                const bool last = frame == frames.back();
                const auto write = [&fb, &exrScratch, params, imagePath, previewPath, attributes, frame, exr,
                                    renderTime, layered] {
                    if (exr) {
                        exr->finish({renderTime}); // its rows are in the file: the header's time, the rename
                    } else if (layered) {
                        render::writeExr(imagePath, fb, params.output, attributes, frame, &exrScratch);
                    } else {
                        // Formats without layers get the beauty; the frame number goes with the
                        // other attributes (as text: JPEG and TIFF keep only a description).
                        auto stamped = attributes;
                        stamped.emplace(stamped.begin(), "frame", std::to_string(frame));
                        image::writeBeauty(imagePath, beautyOf(fb), beautySettings(params, stamped, 0));
                    }
                    if (!previewPath.empty()) {
                        auto stamped = attributes;
                        stamped.emplace(stamped.begin(), "frame", std::to_string(frame));
                        image::writeBeauty(previewPath, beautyOf(fb),
                                           beautySettings(params, stamped, params.output.previewWidth));
                    }
                };
                pending.start(frame, {imagePath, previewPath}, frameStart, write, overlap && !last && !streamed);
                if (!overlap || last) finishPending(0);
            } catch (const Interrupted&) {
                break;
            }
        }
        finishPending(0); // interrupted in the next frame: this one's files still complete
    } catch (const Interrupted&) {
        // A stop that reached a write: that frame is abandoned (its temporaries go).
    } catch (...) {
        // The batch fails (a scene value, the memory guard, a failed write): a frame
        // still being written ends first, and counts when its files are complete.
        try {
            finishPending(0);
        } catch (...) {
        }
        throw;
    }
    progress.finish();
    summary.interrupted = interruptSignal() != 0 && summary.rendered + summary.skipped < summary.frames;
    if (interruptSignal()) removeAllTemporaries();
    summary.totalSeconds = secondsSince(batchStart);
    if (options.progress) log << "hamilton: " << summary << "\n";
    if (options.processEndsAfter && volume) keepUntilExit(std::make_shared<fractal::Volume>(std::move(*volume)));
    return summary;
}

} // namespace hamilton::batch
