#pragma once
/// \file frame_loop.h
/// The one loop over a scene's frames that `hamilton render`, `volume` and `mesh`
/// share (batch.h runs it with their products). Per frame, in order:
///
///   1. stop?        the interrupter (util/interrupt.h) is asked between frames;
///   2. evaluate     the scene at the frame (core/scene.h evaluateFrame);
///   3. clean        temporaries a killed run left beside the frame's files;
///   4. resume       with BatchOptions::resume, a frame whose files are complete
///                   on disk (FrameProduct::isComplete) is skipped;
///   5. check        what only the frame can say (formats, memory): refused with
///                   the reason before any work (FrameProduct::check);
///   6. volume       the frame's volume, reused when its fractal and volume
///                   parameters equal the last build's (VolumeCache);
///   7. make         the product from the volume (a render, a mesh), and the
///                   writes that need the volume (its VDB);
///   8. write        the files made from the product alone: at once, or with
///                   BatchOptions::overlapWrites on a thread of their own while
///                   the next frame's volume builds (PendingWrite).
///
/// Every frame's parameters and output paths are checked before the first
/// frame's work, so a bad frame 240 fails at once, not after 239 frames. Times of
/// the stages (wall clock and process CPU), the progress line and the summary are
/// the loop's; a product only says what it makes.

#include "batch/batch.h"
#include "util/output_kind.h"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace hamilton::fractal {
struct Volume;
struct BuildOptions;
} // namespace hamilton::fractal

namespace hamilton::batch {

/// One file a frame writes, and what it is.
struct OutputFile {
    std::string path;
    OutputKind kind;
};

/// Wall-clock and CPU seconds a product spent writing inside FrameProduct::make (a
/// streamed frame's bands, a VDB), which count to the write stage, not to make's.
struct WriteTime {
    double seconds = 0;
    double cpuSeconds = 0;
    /// Runs `write` and adds its time.
    void measure(const std::function<void()>& write);
};

/// What FrameProduct::make is given besides the frame: what stops it, where its
/// own writes' time goes, and the progress of its stage.
struct MakeContext {
    const Interrupter& interrupter;
    /// The writes make does itself (a streamed frame's bands, a VDB): they count to
    /// the write stage, not to make's.
    WriteTime writeTime;
    /// The fraction (0..1] of the stage done, for the progress line (may be empty).
    std::function<void(double fraction)> progress;
    /// Wall-clock seconds this frame's volume took to build (0: the last frame's
    /// was reused, or none was needed).
    double buildSeconds = 0;
};

/// What a batch makes of each frame: its files, when they are complete, what it
/// needs, and how it is made. One object serves every frame of a batch, in turn.
class FrameProduct {
public:
    virtual ~FrameProduct() = default;

    /// Words of the progress line and summary: the stage ("render", "mesh") and what
    /// a frame done is ("rendered", "meshed"); `label` prefixes the summary
    /// ("mesh: " gives "hamilton: mesh: 3 frames (...)").
    virtual const char* stage() const = 0;
    virtual const char* doneWord() const = 0;
    virtual const char* label() const { return ""; }

    /// The files the frame writes (one path each, already expanded, with its kind:
    /// checkOutputTarget refuses a path of another kind before any frame's work).
    virtual std::vector<OutputFile> outputs(const FrameParams& params) const = 0;
    /// Whether those files are complete on disk, made from these parameters.
    virtual bool isComplete(const FrameParams& params) const = 0;
    /// Refuses the frame before any work (throws what the checks throw).
    virtual void check(const FrameParams& params) { (void)params; }
    /// The volume the frame needs (how to build it), or none (a direct render).
    virtual std::optional<fractal::BuildOptions> volumeFor(const FrameParams& params) const = 0;

    /// The volume is about to be replaced by a new build: let go of what holds its
    /// grids (the render's Embree scene), so that their memory goes first.
    virtual void releaseVolume() {}
    /// Makes the frame from `volume` (null when volumeFor gave none). Returns the
    /// writes left (they read only what make made, not the volume), or an empty
    /// function.
    virtual std::function<void()> make(const FrameParams& params, const fractal::Volume* volume,
                                       MakeContext& context) = 0;
    /// Whether the writes `make` returned may run on a thread of their own while the
    /// next frame builds (false: a streamed frame, whose file is written already).
    virtual bool canOverlap() const { return true; }
    /// Called once a frame's files are complete: a line of its own (the mesh's
    /// counts) to `log`, or nothing.
    virtual void report(int frame, std::ostream& log) { (void)frame, (void)log; }
};

/// Runs `product` over the frames of `options` (empty: defaultFrames(scene)).
/// Throws what the scene, the checks, the builder and the product throw; the frames
/// finished before stay on disk.
BatchSummary runFrames(const Scene& scene, FrameProduct& product, const BatchOptions& options);

} // namespace hamilton::batch
