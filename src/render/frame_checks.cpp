#include "render/frame_checks.h"

#include "fractal/volume.h"
#include "render/exr_output.h"
#include "render/framebuffer.h"
#include "render/renderer.h"
#include "util/error.h"
#include "util/atomic_file.h"
#include "util/format.h"
#include "image/encode.h"

#include <algorithm>

namespace hamilton::render {

namespace {

std::size_t bytesPerPixel(bool adaptive)
{
    return kChannelCount * sizeof(float) + exrPixelBytes() + (adaptive ? adaptivePixelBytes() : 0);
}

} // namespace

bool isStreamedFrame(const FrameParams& params, const image::FrameFormat& format, bool withPreview)
{
    return !withPreview && !usesAdaptiveSampling(params.render) && format.encoding == image::Encoding::Layers;
}

std::size_t frameMemoryBytes(int width, int height, bool adaptive, bool streamed)
{
    const int rows = streamed ? std::min(height, kStreamBandRows) : height;
    const std::size_t pixels = std::size_t(std::max(width, 0)) * std::size_t(std::max(rows, 0));
    return pixels * bytesPerPixel(adaptive && !streamed);
}

void checkFrameMemory(const FrameParams& params, bool streamed)
{
    const RenderSettings& rs = params.render;
    const bool adaptive = usesAdaptiveSampling(rs) && !streamed;
    const std::size_t bytes = frameMemoryBytes(rs.width, rs.height, adaptive, streamed);
    const std::size_t limit = fractal::memoryLimitBytes(params.volume);
    if (bytes <= limit) return;
    throw ResourceError("render: a " + std::to_string(rs.width) + "x" + std::to_string(rs.height) +
                        (streamed ? " frame, streamed " + std::to_string(kStreamBandRows) + " rows at a time," : " frame") +
                        " needs about " + formatBytes(double(bytes)) + " (" +
                        std::to_string(bytesPerPixel(adaptive)) + " bytes per pixel: the framebuffer's layers" +
                        (adaptive ? ", the EXR buffer and adaptive sampling's sums" : " and the EXR buffer") +
                        "), above the limit of " +
                        formatBytes(double(limit)) + " (volume.memory_limit; default half the physical memory)");
}

image::FrameFormat checkFrameOutput(const std::string& path, int width, int height)
{
    checkOutputTarget(path, OutputKind::Image);
    return image::frameFormat(path, width, height);
}

} // namespace hamilton::render
