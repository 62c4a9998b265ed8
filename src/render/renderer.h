#pragma once
/// \file renderer.h
/// Renders one frame of a Hamilton scene to an AOV framebuffer (its files are
/// written by render/film.h).
///
/// Two paths share the camera, the shading and the output:
/// - the volume path ray-marches the `surface` level set of a fractal::Volume through
///   an Embree scene of boxes, one per brick (a leaf and its borders) whose
///   values hold both signs, where the surface can be (accelerator.h, brick.h);
/// - the direct mode (`volume == nullptr`) sphere-traces the analytic distance
///   estimate s(p) = d(p) − ε of the scalar kernel inside a bounding sphere
///   (direct.h). It needs no volume and is the reference the volume path must match.
///
/// With params.render.refine, each volume hit is refined by the analytic estimate:
/// the root of s within ±2 voxels of the volume's hit, bisected to 1/100 voxel, with
/// the analytic normal (detail finer than the voxel size); where s has no root in that
/// window the volume's hit stays.
///
/// Depth (`Z`) is the camera distance along the primary ray, |hit − camera| in world
/// units; background pixels get kFarDepth. A camera inside the solid (s < 0 at the
/// camera) sees the surface at distance 0 on every pixel (Z = 0, normal = −ray).
/// Every random number derives from (render.seed, pixel, sample, index), so the image is
/// bitwise identical for any thread count.

#include "core/params.h"
#include "render/framebuffer.h"
#include "util/memory.h"

#include <cstddef>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace hamilton {
class Interrupter; // util/interrupt.h
}

namespace hamilton::fractal {
struct Volume;
}

namespace hamilton::render {

class Accelerator;

/// The volume's Embree scene (its boxes, bricks and BVH) kept from one frame to the
/// next: frames that render the same volume (a camera, light or color move) build it
/// once. It holds the volume's grids; clear it before a volume is dropped so that
/// their memory goes.
class SceneCache {
public:
    SceneCache();
    ~SceneCache();
    SceneCache(const SceneCache&) = delete;
    SceneCache& operator=(const SceneCache&) = delete;

    void clear();
    /// Scenes built through this cache so far.
    int builds() const { return mBuilds; }

    /// The scene over this volume's grids: the kept one when it was built from the
    /// same grid objects, else a new one (which replaces it, in the old one's brick
    /// memory when that is large enough).
    const Accelerator& sceneFor(const fractal::Volume& volume);

private:
    std::unique_ptr<Accelerator> mScene;
    LargeBuffer mBrickMemory; ///< the last scene's bricks' memory, once it is cleared or replaced
    int mBuilds = 0;
};

struct RenderOptions {
    /// Sphere-trace the analytic distance estimate instead of the volume, even when a
    /// volume is given (`--direct`).
    bool direct = false;
    /// Where the volume's scene is kept between frames (may be null: built per frame).
    SceneCache* sceneCache = nullptr;
    /// Called with the fraction of tiles done (0..1], serialised (never two at once),
    /// from whichever thread finished a tile; the last call reports 1.
    std::function<void(double fraction)> progress;
    /// Asked before each tile; when it says stop, the render throws Interrupted
    /// (util/interrupt.h). Null: the render runs to the end.
    const Interrupter* interrupter = nullptr;
};

/// Where the time of one frame went. Seconds are summed over threads (CPU seconds)
/// except wallSeconds; counts are exact.
struct RenderStats {
    double wallSeconds = 0;       ///< the whole call, wall clock
    double setupSeconds = 0;      ///< building the Embree scene (wall clock)
    double traversalSeconds = 0;  ///< Embree BVH traversal, excluding the marcher
    double marchSeconds = 0;      ///< sphere tracing, root finding and normals
    double shadeSeconds = 0;      ///< lighting, shadows/AO set-up, framebuffer writes (less their rays)
    std::size_t primaryRays = 0;
    std::size_t shadowRays = 0;
    std::size_t aoRays = 0;
    std::size_t hits = 0;         ///< primary rays that hit the surface
    std::size_t boxes = 0;        ///< boxes in the Embree scene (0 in direct mode)
    std::size_t boxVisits = 0;    ///< boxes marched, all rays (volume path)
    std::size_t marchSteps = 0;   ///< samples of the level set taken while marching
};

std::ostream& operator<<(std::ostream& os, const RenderStats& s);

/// Renders `params` at params.render.width × height with params.render.samples
/// stratified samples per pixel. `volume == nullptr` (or options.direct) selects the
/// direct mode.
///
/// Film (docs/DESIGN.md §6, "Lights, sky, lens and sampling"):
/// - Pixel filter: `box` (the default) places a pixel's samples in its own square;
///   `blackman-harris` (width 1.5 pixels) maps the same stratified offsets through the
///   filter's inverse CDF (filter importance sampling, sampling.h), so every sample has
///   weight 1 and a pixel stays the mean of its own samples.
/// - Adaptive sampling (render.adaptive_threshold > 0): after the first pass, rounds
///   add samples [m, min(2m, max_samples)) for m = samples, 2·samples, … to the pixels
///   whose error estimate max(s, c)/√m exceeds the threshold (s: the standard deviation
///   of the square root of the pixel's sample luminance, clamped to [0, 1], a display
///   measure; c: the largest difference of its mean from a 4-neighbour's). Each round reads the whole frame after the previous
///   one, so the choice does not depend on tiles or threads.
/// - Exposure: R, G, B (the beauty, background included) are multiplied by
///   2^render.exposure; alpha and the AOVs are not. The EXR stays scene-linear.
/// - Thin lens: camera.aperture > 0 (camera.h), lens samples from the pixel's R2 points.
///
/// Throws ValueError for a degenerate camera (zero or parallel up vector, fov outside
/// (0, 180) degrees, non-finite values, a lens with no focus distance), a non-positive
/// image size or sample count, max_samples below samples with adaptive sampling on,
/// and a volume without a surface grid.
Framebuffer renderFrame(const FrameParams& params, const fractal::Volume* volume,
                        const RenderOptions& options = {}, RenderStats* stats = nullptr);

/// renderFrame into `fb`, whose planes are reused when they already hold as many
/// pixels: a batch renders every frame into one framebuffer, so its 60 bytes per
/// pixel are allocated and faulted in once. Same pixels as renderFrame.
void renderFrameInto(Framebuffer& fb, const FrameParams& params, const fractal::Volume* volume,
                     const RenderOptions& options = {}, RenderStats* stats = nullptr);

/// Receives each band of a frame rendered by renderFrameBands: `band` holds rows
/// [y0, y0 + band.height) of the frame (band.width == the frame's width).
using BandSink = std::function<void(const Framebuffer& band, int y0)>;

/// renderFrameInto a band of rows at a time, top to bottom: `band` is reshaped to
/// hold `bandRows` rows (rounded up to whole tiles; the last band may hold fewer),
/// rendered, and handed to `sink` before the next band reuses its memory. The
/// pixels are renderFrameInto's, bit for bit (the same tiles; samples are seeded by
/// the pixel's place in the frame). A writer that streams the bands to a file
/// needs a band's memory instead of the frame's: 60 bytes a pixel, 124 MB at
/// 1920×1080, whose first touch on this kind of virtual machine cost 11 % of the
/// classic still's CPU. Throws ValueError with adaptive sampling (its rounds read
/// the whole frame) and what renderFrameInto throws; an exception from `sink`
/// ends the render.
void renderFrameBands(Framebuffer& band, int bandRows, const FrameParams& params, const fractal::Volume* volume,
                      const RenderOptions& options, const BandSink& sink, RenderStats* stats = nullptr);

/// Whether render.background is opaque: any colour but black. The frame's alpha is
/// then 1 everywhere and R, G, B hold the background where it shows (as Blender's
/// Film ▸ Transparent off); over black (the default) A is the fraction of samples
/// that hit and R, G, B are premultiplied: 0 where A is 0, so an "over" in a
/// compositor adds no veil.
bool isOpaqueBackground(const RenderSettings& rs);

/// Whether these settings refine pixels adaptively (render.adaptive_threshold > 0
/// and render.max_samples above render.samples).
bool usesAdaptiveSampling(const RenderSettings& rs);

/// Bytes per pixel that adaptive sampling keeps for the frame (its running sums),
/// for the memory estimate of frame_checks.h.
std::size_t adaptivePixelBytes();

} // namespace hamilton::render
