#pragma once
/// \file exr_output.h
/// The EXR layout of a frame (render/film.h writes frames through it): which
/// channels a file holds (output.layers: the channels of those layers, in Channel
/// order, R, G, B, A and albedo as half floats, the others as float), its
/// compression (output.compression), its attributes, and the conversion of the
/// framebuffer's planes into the file's types. The bytes go through
/// image::writeLayers and image::LayerStream (image/frame_file.h).

#include "core/params.h"
#include "render/framebuffer.h"

#include <cstddef>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace hamilton::render {

/// Staging memory of writeExr (the interleaved pixels in the file's types), kept by a
/// caller that writes many frames so that each write reuses it.
struct ExrScratch {
    std::vector<unsigned char, DefaultInitAllocator<unsigned char>> bytes;
};

/// Writes `fb` to `path` as one EXR (written to a temporary beside it and renamed):
/// ZIP compression; R,G,B,A half (premultiplied); Z, N.X/Y/Z, P.X/Y/Z, iterations.Y
/// float; albedo.R/G/B half (a color); raw.R/G/B half (the beauty before the denoiser,
/// only when fb.denoised). `frame` is stored as the int attribute
/// "hamilton:frame", each (key, value) as the string attribute "hamilton:<key>".
/// Compression runs on as many threads as TBB may use. `scratch` (may be null) is
/// reused between calls. Throws IoError when the file cannot be written.
void writeExr(const std::string& path, const Framebuffer& fb,
              const std::vector<std::pair<std::string, std::string>>& stringAttributes, int frame,
              ExrScratch* scratch = nullptr);

/// writeExr with the layers and compression of `output` (output.layers: the
/// channels of those layers only, in the order above, at the same types;
/// output.compression: OpenEXR's name[:level], validated by core/validate.h).
void writeExr(const std::string& path, const Framebuffer& fb, const OutputSettings& output,
              const std::vector<std::pair<std::string, std::string>>& stringAttributes, int frame,
              ExrScratch* scratch = nullptr);

/// writeExr a band of rows at a time (renderFrameBands' sink): the file is opened
/// with its header at construction, takes each band in order (write), and appears
/// at `path` when finish() succeeds. `lateAttributes` (key, width) are attributes
/// "hamilton:<key>" known only at the end (the render's time): a string, for which
/// the header holds `width` spaces and finish() writes the value there,
/// right-aligned; or, at width image::kLateFloat, a float whose four bytes finish()
/// writes from the value's text (image/frame_file.h). The pixels are writeExr's of the whole frame, bit for bit (the
/// same conversion per channel; writeExr is one band). The raw layer is written only
/// for a `denoised` frame (Framebuffer::denoised). Throws as writeExr.
class ExrStream {
public:
    ExrStream(const std::string& path, int width, int height, const OutputSettings& output,
              const std::vector<std::pair<std::string, std::string>>& stringAttributes, int frame,
              const std::vector<std::pair<std::string, int>>& lateAttributes = {}, ExrScratch* scratch = nullptr,
              bool denoised = false);
    ~ExrStream();
    ExrStream(const ExrStream&) = delete;
    ExrStream& operator=(const ExrStream&) = delete;
    /// Rows [y0, y0 + band.height) of the frame (band.width its width).
    void write(const Framebuffer& band, int y0);
    /// Once every row is written: the late attributes' values (key, value), then the rename.
    void finish(const std::vector<std::pair<std::string, std::string>>& lateValues = {});

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

/// Bytes per pixel of the interleaved EXR buffer (the file's own channel types),
/// for the memory estimate of frame_checks.h.
std::size_t exrPixelBytes();

} // namespace hamilton::render
