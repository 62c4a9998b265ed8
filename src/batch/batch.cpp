/// \file batch.cpp
/// renderBatch (batch.h): the render product of the frame loop, and the
/// completeness tests that --resume and `farm status` read.

#include "batch/batch.h"

#include "batch/frame_loop.h"
#include "core/scene_params.h"
#include "fractal/vdb_check.h"
#include "fractal/volume.h"
#include "hamilton/version.h"
#include "image/frame_file.h"
#include "render/film.h"
#include "render/frame_checks.h"
#include "render/renderer.h"
#include "util/atomic_file.h"
#include "util/format.h"
#include "util/frames.h"
#include "util/interrupt.h"
#include "util/progress.h"

#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace hamilton::batch {

bool isFrameComplete(const std::string& path, const std::string& sceneHash, int frame, const std::string& renderMode,
                     int width, int height)
{
    const auto isThisFrame = [&](const image::FrameStamp& stamp) {
        return stamp.readable && stamp.frame == frame && stamp.sceneHash == sceneHash &&
               stamp.renderMode == renderMode && (width <= 0 || (stamp.width == width && stamp.height == height));
    };
    // The header first: a file that is another frame, scene, mode or size is not this
    // frame, and its pixels (a few bytes may declare gigabytes of them) are not read.
    if (!isThisFrame(image::readFrameStamp(path, false))) return false;
    const image::FrameStamp stamp = image::readFrameStamp(path);
    return isThisFrame(stamp) && (stamp.preview.empty() || isPreviewComplete(stamp.preview));
}

bool isPreviewComplete(const std::string& path) { return image::readFrameStamp(path).readable; }

bool isVolumeFileComplete(const std::string& path, const std::vector<std::string>& grids)
{
    return !fractal::vdbFileProblem(path, grids);
}

std::vector<std::string> volumeFileGrids(const FrameParams& params)
{
    std::vector<std::string> names;
    for (int g = 0; g < int(VdbGrid::Count); ++g) {
        const VdbGrid grid = VdbGrid(g);
        if (grid != VdbGrid::Surface && !params.output.hasGrid(grid)) continue;
        if (grid == VdbGrid::OrbitTrap && !fractal::orbitTrapFor(params.material)) continue;
        names.push_back(vdbGridNames().nameOf(g));
    }
    return names;
}

void describe(std::ostream& os, const BatchSummary& s, const char* doneWord, const char* stage)
{
    // Per rendered frame: the frames' own times (each from its start, or the previous
    // frame's end when its build overlapped that frame's write, to its last file),
    // which add up to the wall time of the rendered frames.
    double frameSeconds = 0;
    for (const auto& f : s.frameSeconds) frameSeconds += f.second;
    char buffer[400];
    const double perFrame = s.rendered > 0 ? frameSeconds / s.rendered : 0;
    std::snprintf(buffer, sizeof buffer,
                  "%s (%d %s, %d skipped) in %.2f s: build %.2f s (%s), %s %.2f s, "
                  "write %.2f s; %.3f s per %s frame",
                  countOf(s.frames, "frame").c_str(), s.rendered, doneWord, s.skipped, s.totalSeconds, s.buildSeconds,
                  countOf(s.volumeBuilds, "volume").c_str(), stage, s.renderSeconds, s.writeSeconds, perFrame, doneWord);
    os << buffer;
}

std::ostream& operator<<(std::ostream& os, const BatchSummary& s)
{
    describe(os, s, "rendered", "render");
    return os;
}

namespace {

/// Whether a frame reads or writes the `iterations` grid: palette coloring reads
/// it at the hits, an EXR (`layered`) with the iterations layer stores it, and a
/// --vdb frame whose output.grids names it (`withVdb`) writes it. Otherwise the build skips it (its leaves,
/// their copies and their surface samples) and nothing written changes.
bool needsIterationsGrid(const FrameParams& params, bool layered, bool withVdb)
{
    if (withVdb || params.material.colorMode == ColorMode::Palette) return true;
    return layered && params.output.hasLayer(ExrLayer::Iterations);
}

/// A frame's paths: its image, its VDB and its preview ("" when not asked).
struct RenderPaths {
    std::string image, vdb, preview;
    explicit RenderPaths(const FrameParams& params)
        : image(expandFramePattern(params.output.image, params.frame)),
          vdb(params.output.vdb.empty() ? "" : expandFramePattern(params.output.vdb, params.frame)),
          preview(params.output.preview.empty() ? "" : expandFramePattern(params.output.preview, params.frame))
    {
    }
};

/// The render product: a frame's pictures through a Film (render/film.h) and,
/// with output.vdb, its volume.
class RenderProduct final : public FrameProduct {
public:
    RenderProduct(const Scene& scene, const BatchOptions& options)
        : mScene(scene), mOptions(options), mHash(options.sceneHash.empty() ? sceneHash(scene) : options.sceneHash),
          mMode(options.direct ? "direct" : "volume")
    {
    }

    const char* stage() const override { return "render"; }
    const char* doneWord() const override { return "rendered"; }

    std::vector<OutputFile> outputs(const FrameParams& params) const override
    {
        const RenderPaths paths(params);
        std::vector<OutputFile> out{{paths.image, OutputKind::Image}};
        if (!paths.vdb.empty()) out.push_back({paths.vdb, OutputKind::Volume});
        if (!paths.preview.empty()) out.push_back({paths.preview, OutputKind::Image});
        return out;
    }

    bool isComplete(const FrameParams& params) const override
    {
        const RenderPaths paths(params);
        return isFrameComplete(paths.image, mHash, params.frame, mMode, params.render.width, params.render.height) &&
               (paths.vdb.empty() || isVolumeFileComplete(paths.vdb, volumeFileGrids(params))) &&
               (paths.preview.empty() || isPreviewComplete(paths.preview));
    }

    /// The film (formats asked of OpenImageIO once a frame) and the memory the frame
    /// needs: a streamed frame needs one band's.
    void check(const FrameParams& params) override
    {
        const RenderPaths paths(params);
        mFilm = std::make_unique<render::Film>(params, params.frame, paths.image, paths.preview, &mFilmMemory);
        if (!paths.vdb.empty()) checkOutputTarget(paths.vdb, OutputKind::Volume);
        render::checkFrameMemory(params, mFilm->isStreamed());
    }

    std::optional<fractal::BuildOptions> volumeFor(const FrameParams& params) const override
    {
        const bool withVdb = !params.output.vdb.empty();
        if (mOptions.direct && !withVdb) return std::nullopt;
        fractal::BuildOptions build;
        // The fog grid is only written, never rendered; output.grids may leave it out.
        build.buildDensity = withVdb && params.output.hasGrid(VdbGrid::Density);
        build.buildIterations =
            needsIterationsGrid(params, mFilm->isLayered(), withVdb && params.output.hasGrid(VdbGrid::Iterations));
        build.orbitTrap = fractal::orbitTrapFor(params.material); // the orbit_trap grid, when colored by it
        return build;
    }

    bool canOverlap() const override { return !mStreamed; }

    void releaseVolume() override { mSceneCache.clear(); }

    std::function<void()> make(const FrameParams& params, const fractal::Volume* volume,
                               MakeContext& context) override
    {
        const std::shared_ptr<render::Film> film = std::move(mFilm);
        mStreamed = film->isStreamed();
        film->begin({{"scene_hash", mHash},
                     {"render_mode", mMode},
                     {"scene", mScene.path},
                     {"creator", std::string("hamilton ") + kVersion}});
        const double renderSeconds = render(*film, params, volume, context);
        WriteTime& writeTime = context.writeTime;
        // The VDB is written here, before the next frame frees this volume (an
        // overlapped VDB write would hold two volumes at once).
        const RenderPaths paths(params);
        if (!paths.vdb.empty())
            writeTime.measure([&] {
                fractal::writeVdb(paths.vdb, *volume, {params.fractal, params.volume, params.frame},
                                  params.output.grids);
            });
        // The pictures read the framebuffer (and the film's memory) only.
        return [this, film, renderSeconds] { film->finish(mFramebuffer, renderSeconds); };
    }

private:
    /// Renders the frame into the film (a band at a time when it streams); returns
    /// the render's seconds, less the bands' writes.
    double render(render::Film& film, const FrameParams& params, const fractal::Volume* volume,
                  MakeContext& context)
    {
        render::RenderOptions options;
        options.direct = mOptions.direct;
        options.sceneCache = &mSceneCache;
        options.interrupter = &context.interrupter;
        options.progress = context.progress;
        const fractal::Volume* renderVolume = mOptions.direct ? nullptr : volume;
        const double writtenBefore = context.writeTime.seconds;
        const auto start = std::chrono::steady_clock::now();
        if (film.isStreamed())
            render::renderFrameBands(mFramebuffer, render::kStreamBandRows, params, renderVolume, options,
                                     [&](const render::Framebuffer& band, int y0) {
                                         context.writeTime.measure([&] { film.writeBand(band, y0); });
                                     });
        else
            render::renderFrameInto(mFramebuffer, params, renderVolume, options);
        return secondsSince(start) - (context.writeTime.seconds - writtenBefore);
    }

    const Scene& mScene;
    const BatchOptions& mOptions;
    const std::string mHash, mMode;
    std::unique_ptr<render::Film> mFilm; ///< the checked frame's film, until make takes it
    render::FilmMemory mFilmMemory;     ///< reused by every frame's film
    render::Framebuffer mFramebuffer;   ///< reused by every frame (no page faults after the first)
    render::SceneCache mSceneCache;     ///< the volume's Embree scene, while the volume holds
    bool mStreamed = false;             ///< the last frame made was streamed
};

} // namespace

BatchSummary renderBatch(const Scene& scene, const BatchOptions& options)
{
    RenderProduct product(scene, options);
    return runFrames(scene, product, options);
}

} // namespace hamilton::batch
