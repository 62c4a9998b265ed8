#pragma once
/// \file batch.h
/// The batches of `hamilton render`, `hamilton volume` and `hamilton mesh`: one
/// loop over a scene's frames (frame_loop.h: volume reuse, resume, checks, stops,
/// timing) with a product per command:
///
/// - renderBatch: each frame's pictures (render/film.h: the image in the format of
///   its extension, every layer in EXR, and output.preview) and, with output.vdb,
///   its volume. The frames' files are stamped with the scene's hash, the frame and
///   the render mode ("hamilton:render_mode": "volume" or "direct").
/// - volumeBatch: each frame's volume as an OpenVDB file.
/// - meshBatch: each frame's mesh of the `surface` level set (mesh/mesh.h).
///
/// Common to all three:
/// - Volumes are cached: a frame whose fractal and volume parameters equal the
///   previous frame's reuses its volume (a camera-only animation builds one).
/// - Every file is written to a temporary and renamed (util/atomic_file.h).
/// - Resume (BatchOptions::resume): a frame is skipped when its files are complete:
///   a render's frame file reads back whole and its header names the same scene
///   hash, frame and render mode, its VDB (when one is requested) reads back, and
///   its preview (when one is requested, or its header names one in
///   "hamilton:preview") reads back; a mesh's file is whole and its tag names the
///   same scene and settings; a volume reads back with every grid.
/// - Stopping: the work asks BatchOptions::interrupter (util/interrupt.h) between
///   frames and inside the build and the render. By default that is SIGINT/SIGTERM
///   (handled while the batch runs, with handleSignals): the batch stops, removes
///   temporaries and reports itself interrupted; a second signal removes
///   temporaries and exits at once (status 130).
/// - Overlap (BatchOptions::overlapWrites, off by default): a frame's pictures are
///   written on a thread of their own while the next frame's volume builds; the next
///   frame renders only after that write has ended, into the same framebuffer. A
///   failed write fails the batch as before (one frame later); a stop during the next
///   build lets the write finish, and that frame counts as rendered.
/// - A frame made in a batch is bitwise identical to the same frame made alone:
///   each frame depends on its FrameParams only.

#include "core/scene.h"
#include "mesh/mesh.h"

#include <functional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace hamilton {
class Interrupter; // util/interrupt.h
}

namespace hamilton::batch {

struct BatchOptions {
    std::vector<int> frames;      ///< frames to render, in order; empty: defaultFrames(scene)
    std::string sceneHash;        ///< written to every header; empty: sceneHash(scene)
    bool resume = false;          ///< skip frames that are complete on disk
    bool direct = false;          ///< render: the analytic distance estimate, no volume
    bool progress = true;         ///< print the progress line and summary to `log`
    bool interactive = false;     ///< redraw the progress line in place (a terminal)
    bool handleSignals = true;    ///< install SIGINT/SIGTERM handlers for the batch
    /// What stops the batch (util/interrupt.h), asked between frames and inside the
    /// build and the render; null: SIGINT/SIGTERM (a SignalInterrupter).
    const Interrupter* interrupter = nullptr;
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
    int rendered = 0;        ///< frames made (rendered, meshed, built)
    int skipped = 0;         ///< complete on disk (resume)
    int volumeBuilds = 0;
    double totalSeconds = 0;
    double buildSeconds = 0; ///< fractal::buildVolume
    double renderSeconds = 0; ///< the product's own stage: renderFrame, meshVolume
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

/// "3 frames (2 rendered, 1 skipped) in 1.20 s: build 0.30 s (1 volumes), render
/// 0.70 s, write 0.10 s; 0.550 s per rendered frame", with `doneWord` for
/// "rendered" and `stage` for "render".
void describe(std::ostream& os, const BatchSummary& s, const char* doneWord, const char* stage);

/// describe(os, s, "rendered", "render").
std::ostream& operator<<(std::ostream& os, const BatchSummary& s);

/// Renders the frames. Throws what the scene, the volume builder, the renderer or
/// the writers throw (the frames finished before stay on disk).
BatchSummary renderBatch(const Scene& scene, const BatchOptions& options = {});

/// Builds each frame's volume and writes it to `output` (a frame pattern, or a
/// file for one frame) with the frame's metadata; `half` stores half floats (as
/// volume.half_float). Prints a line per volume (voxels, times, the file's size) to
/// options.log.
BatchSummary volumeBatch(const Scene& scene, const std::string& output, bool half, const BatchOptions& options = {});

/// What meshBatch makes of each frame.
struct MeshBatchSettings {
    std::string output;       ///< frame pattern (or a file for one frame): .ply, .obj or .stl
    mesh::MeshOptions mesh;   ///< adaptivity, normals, scale or size (mesh.h); iterations: PLY only
    bool check = false;       ///< count boundary, non-manifold and misoriented edges, say whether watertight
};

/// Meshes each frame's `surface` level set and writes it to settings.output. Each
/// file's tag names the scene (file and --set, options.sceneHash), the frame and
/// every setting that changes the mesh, so --resume keeps only meshes made with
/// these settings. Prints a line per mesh (counts, times, size; with `check` its
/// topology) to options.log.
BatchSummary meshBatch(const Scene& scene, const MeshBatchSettings& settings, const BatchOptions& options = {});

/// True when the frame file at `path` (any format) is a complete frame `frame` of the scene with hash
/// `sceneHash` rendered in `renderMode` ("volume" or "direct"), `width` × `height`
/// pixels (0: any size): it exists, its header names them and declares that size,
/// its pixels read back, and the preview its header names ("hamilton:preview",
/// written with the frame) exists and reads back. The header is checked before any
/// pixel is read: a small file declaring a huge image of another size costs nothing.
bool isFrameComplete(const std::string& path, const std::string& sceneHash, int frame,
                     const std::string& renderMode, int width = 0, int height = 0);

/// True when the VDB file at `path` is whole and holds `grids` (by default those a
/// `--vdb` frame writes with the default output.grids: surface, density,
/// iterations): fractal::vdbFileProblem finds nothing. A zero-length, random or
/// cut-short file is not complete.
bool isVolumeFileComplete(const std::string& path,
                          const std::vector<std::string>& grids = {"surface", "density", "iterations"});

/// The grids a frame's VDB file holds: surface, and those of density, iterations
/// and orbit_trap (this one only when the material colours by an orbit trap) that
/// output.grids names, in the file's order.
std::vector<std::string> volumeFileGrids(const FrameParams& params);

/// True when the preview picture at `path` exists and every pixel reads back (a
/// missing, zero-length or cut-short preview is not complete).
bool isPreviewComplete(const std::string& path);

} // namespace hamilton::batch
