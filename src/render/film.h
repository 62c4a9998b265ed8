#pragma once
/// \file film.h
/// Where a frame's pixels go (pbrt's Film): the frame's file in the format of its
/// extension, its preview, and the layers, stamp and streaming of both. The batch
/// makes one Film a frame; nothing else chooses formats or writes pictures.
///
/// - Formats: an EXR holds the layers of output.layers (exr_output.h: channel
///   types, compression); any other format OpenImageIO writes (PNG, JPEG, TIFF,
///   HDR, ...) holds the beauty, through output.view over render.background
///   (image/encode.h). output.preview is a second picture of the beauty, downscaled
///   to output.preview_width.
/// - Stamp: every file carries the frame number and the caller's attributes as
///   "hamilton:KEY" (EXR attributes; the other formats as text, and in
///   ImageDescription where a format keeps only that), the render's seconds
///   ("hamilton:render_seconds") and, with a preview, its absolute path
///   ("hamilton:preview"): what `--resume` reads back (batch/batch.h).
/// - Streaming: an EXR frame with nothing else to make from the whole frame (no
///   preview, no adaptive rounds: isStreamedFrame) goes to its file a band of
///   kStreamBandRows rows at a time as the renderer hands them over, so the frame
///   never needs its whole framebuffer (docs/DESIGN.md §7, "Streamed EXR frames").
/// - Every file appears at its path only once it is complete (a temporary beside
///   it, renamed after the write; util/atomic_file.h).

#include "core/params.h"
#include "render/framebuffer.h"

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace hamilton::render {

class ExrStream;
struct ExrScratch;

/// (key, value) pairs stamped on a frame's files as "hamilton:KEY".
using FrameAttributes = std::vector<std::pair<std::string, std::string>>;

/// Memory a batch keeps from one frame's Film to the next (the EXR staging buffer),
/// so that every frame after the first reuses it.
class FilmMemory {
public:
    FilmMemory();
    ~FilmMemory();
    FilmMemory(const FilmMemory&) = delete;
    FilmMemory& operator=(const FilmMemory&) = delete;
    ExrScratch& exr() { return *mExr; }

private:
    std::unique_ptr<ExrScratch> mExr;
};

class Film {
public:
    /// The film of frame `frame` of `params` (its render size, output settings,
    /// view and background), written to `imagePath` and, when `previewPath` is not
    /// empty, its preview. Throws IoError, before any work, when a path cannot
    /// receive the frame (render/frame_checks.h checkFrameOutput).
    Film(const FrameParams& params, int frame, std::string imagePath, std::string previewPath,
         FilmMemory* memory = nullptr);
    ~Film();
    Film(const Film&) = delete;
    Film& operator=(const Film&) = delete;

    const std::string& imagePath() const { return mImagePath; }
    const std::string& previewPath() const { return mPreviewPath; }
    /// The files this film writes (the image, and the preview when there is one).
    std::vector<std::string> paths() const;
    /// Whether the image holds layers (EXR) rather than the beauty alone.
    bool isLayered() const { return mLayered; }
    /// Whether the frame goes to its file a band at a time (writeBand).
    bool isStreamed() const { return mStreamed; }

    /// Starts the frame, stamped with `attributes`: a streamed frame's file is
    /// opened (its header written) here.
    void begin(FrameAttributes attributes);
    /// A streamed frame's rows [y0, y0 + band.height), in order: the renderer's
    /// band sink (renderFrameBands).
    void writeBand(const Framebuffer& band, int y0);
    /// Ends the frame, its render having taken `renderSeconds`: writes the image
    /// from `fb` (the whole frame; ignored when streamed) and the preview; each file
    /// appears at its path, complete. Throws IoError when a write fails.
    void finish(const Framebuffer& fb, double renderSeconds);

private:
    FrameParams mParams;
    int mFrame;
    std::string mImagePath, mPreviewPath;
    bool mLayered = false, mStreamed = false;
    FilmMemory mLocalMemory;
    FilmMemory& mMemory;
    FrameAttributes mAttributes;
    std::unique_ptr<ExrStream> mStream;
    int mNextRow = 0; ///< the first row the next band of a streamed frame holds
};

} // namespace hamilton::render
