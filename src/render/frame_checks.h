#pragma once
/// \file frame_checks.h
/// What a frame must satisfy before any work is done for it: its image fits in
/// memory (the frame's memory guard, as the volume has its own) and its output
/// can be written as asked. Each is refused with the reason before anything is
/// built or rendered, not after (std::bad_alloc, a writer that fails at the end).

#include "core/params.h"
#include "image/encode.h"

#include <cstddef>
#include <string>

namespace hamilton::render {

/// Rows of a band when a frame is streamed (renderFrameBands, ExrStream): 4 tile
/// rows, 7.4 MB of framebuffer at 1920 pixels a row instead of 124 MB for the frame.
inline constexpr int kStreamBandRows = 64;

/// Whether a batch streams the frame a band of rows at a time to a file of `format`
/// (checkFrameOutput's): the file is EXR (every layer), no preview is made from the
/// frame (`withPreview` false), there are no adaptive rounds and no denoiser (they
/// read the whole frame).
bool isStreamedFrame(const FrameParams& params, const image::FrameFormat& format, bool withPreview);

/// Bytes a width × height frame holds at its peak: the framebuffer's float
/// planes and the interleaved EXR buffer they are written through, plus the
/// per-pixel sums adaptive sampling keeps when `adaptive` (renderer.h) and the
/// denoiser's planes when `denoised` (denoise.h); for a `streamed` frame, those of
/// one band of kStreamBandRows rows.
std::size_t frameMemoryBytes(int width, int height, bool adaptive = false, bool streamed = false,
                             bool denoised = false);

/// Throws ResourceError when frameMemoryBytes(render.width, render.height,
/// adaptive sampling on, `streamed`, render.denoise) exceeds the memory limit (volume.memory_limit,
/// or half the physical memory: fractal::memoryLimitBytes), naming both in GiB.
void checkFrameMemory(const FrameParams& params, bool streamed = false);

/// Throws IoError when `path` cannot receive a width × height frame: a directory,
/// a device or pipe (util/atomic_file.h), or a format that cannot hold it
/// (image::frameFormat: no extension, no OpenImageIO writer, no color, too large).
/// Any format OpenImageIO writes works: EXR gets every layer, the others the beauty
/// (image/encode.h). Returns the format, so that a caller asks OpenImageIO once.
image::FrameFormat checkFrameOutput(const std::string& path, int width = 0, int height = 0);

} // namespace hamilton::render
