#pragma once
/// \file batch.h
/// The batch driver of `hamilton render`: renders a list of frames of a scene to
/// EXR (and optionally VDB) files.
///
/// - Volumes are cached: a frame whose fractal and volume parameters equal the
///   previous frame's reuses its volume (a camera-only animation builds one).
/// - The frame's format follows its extension (image/encode.h): EXR holds every
///   layer, PNG, JPEG, TIFF, HDR, ... the beauty. `output.preview` writes a second
///   picture of the beauty beside each frame (downscaled to output.preview_width).
/// - Every file is written to a temporary and renamed (util/atomic_file.h).
/// - Resume: a frame is skipped when its EXR exists, reads back whole, and its header
///   names the same scene hash ("hamilton:scene_hash"), frame ("hamilton:frame") and
///   render mode ("hamilton:render_mode": "volume" or "direct"; non-EXR frames carry
///   them as text and in ImageDescription), its VDB (when one is requested) reads
///   back, and its preview (when one is requested, or its header names one in
///   "hamilton:preview") reads back.
/// - SIGINT/SIGTERM: the batch stops after the current frame, removes temporaries and
///   reports itself interrupted; a second signal removes temporaries and exits at once
///   (status 130).
/// - Overlap (BatchOptions::overlapWrites, off by default): a frame's pictures are
///   written on a thread of their own while the next frame's volume builds; the next
///   frame renders only after that write has ended, into the same framebuffer. A
///   failed write fails the batch as before (one frame later); a stop during the next
///   build lets the write finish, and that frame counts as rendered.
/// - A frame rendered in a batch is bitwise identical to the same frame rendered
///   alone: each frame depends on its FrameParams only.

#include "core/scene.h"

#include <functional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace hamilton::batch {

struct BatchOptions {
    std::vector<int> frames;      ///< frames to render, in order; empty: defaultFrames(scene)
    std::string sceneHash;        ///< written to every header; empty: sceneHash(scene)
    bool resume = false;          ///< skip frames that are complete on disk
    bool direct = false;          ///< render the analytic distance estimate, no volume
    bool progress = true;         ///< print the progress line and summary to `log`
    bool interactive = false;     ///< redraw the progress line in place (a terminal)
    bool handleSignals = true;    ///< install SIGINT/SIGTERM handlers for the batch
    /// Write a frame's pictures (EXR or another format, and its preview) on a thread
    /// of their own while the next frame's volume builds (never with one thread, for
    /// the last frame, or when the next frame reuses the volume). The same files and
    /// pixels either way; a frame counts as rendered once its files are complete.
    /// Off: on 2 cores it was not measurably faster (docs/DESIGN.md §7, "Overlap";
    /// `bench_batch --overlap both` compares).
    bool overlapWrites = false;
    std::ostream* log = nullptr;  ///< progress and summary; nullptr: std::cerr
    /// The process ends when the batch returns (the command line): the last volume
    /// is left to the exit (util/process.h keepUntilExit), not freed node by node.
    bool processEndsAfter = false;
};

/// Where the time of a batch went (wall-clock seconds).
struct BatchSummary {
    int frames = 0;          ///< frames requested
    int rendered = 0;
    int skipped = 0;         ///< complete on disk (resume)
    int volumeBuilds = 0;
    double totalSeconds = 0;
    double buildSeconds = 0; ///< fractal::buildVolume
    double renderSeconds = 0; ///< renderFrame
    /// EXR and VDB output; an overlapped write's time overlaps the next frame's build
    double writeSeconds = 0;
    /// CPU seconds of the whole process (all threads, user + system) in each stage:
    /// independent of other load on the machine, unlike the wall-clock times. The CPU
    /// of an overlapped write counts to the stage the batch's thread is in meanwhile
    /// (the next build), its wait for the write to `write`.
    double buildCpuSeconds = 0, renderCpuSeconds = 0, writeCpuSeconds = 0;
    bool interrupted = false; ///< stopped by SIGINT/SIGTERM before the last frame
    int lastFrame = 0;       ///< the last frame finished (rendered or skipped)
    /// Each rendered frame: its number and wall-clock seconds, from its start (or the
    /// previous frame's end, when its build overlapped that frame's write) to its last
    /// file: they add up to the wall time of the rendered frames.
    std::vector<std::pair<int, double>> frameSeconds;
};

std::ostream& operator<<(std::ostream& os, const BatchSummary& s);

/// Renders the frames. Throws what the scene, the volume builder, the renderer or
/// the writers throw (the frames finished before stay on disk).
BatchSummary renderBatch(const Scene& scene, const BatchOptions& options = {});

/// True when the frame file at `path` (any format) is a complete frame `frame` of the scene with hash
/// `sceneHash` rendered in `renderMode` ("volume" or "direct"): it exists, its
/// header names them, its pixels read back, and the preview its header names
/// ("hamilton:preview", written with the frame) exists and reads back.
bool isFrameComplete(const std::string& path, const std::string& sceneHash, int frame,
                     const std::string& renderMode);

/// True when the VDB file at `path` is whole and holds the grids a `--vdb` frame
/// writes (surface, density, iterations): fractal::vdbFileProblem finds nothing.
/// A zero-length, random or cut-short file is not complete.
bool isVolumeFileComplete(const std::string& path);

/// True when the preview picture at `path` exists and every pixel reads back (a
/// missing, zero-length or cut-short preview is not complete).
bool isPreviewComplete(const std::string& path);

/// The number of the signal that asked the running batch to stop, or 0.
int stopRequested();

} // namespace hamilton::batch
