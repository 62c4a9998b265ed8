#include "render/frame_checks.h"

#include "fractal/volume.h"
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

std::size_t frameMemoryBytes(int width, int height, bool adaptive)
{
    const std::size_t pixels = std::size_t(std::max(width, 0)) * std::size_t(std::max(height, 0));
    return pixels * bytesPerPixel(adaptive);
}

void checkFrameMemory(const FrameParams& params)
{
    const RenderSettings& rs = params.render;
    const bool adaptive = usesAdaptiveSampling(rs);
    const std::size_t bytes = frameMemoryBytes(rs.width, rs.height, adaptive);
    const std::size_t limit = fractal::memoryLimitBytes(params.volume);
    if (bytes <= limit) return;
    throw ResourceError("render: a " + std::to_string(rs.width) + "x" + std::to_string(rs.height) +
                        " frame needs about " + formatBytes(double(bytes)) + " (" +
                        std::to_string(bytesPerPixel(adaptive)) + " bytes per pixel: the framebuffer's layers" +
                        (adaptive ? ", the EXR buffer and adaptive sampling's sums" : " and the EXR buffer") +
                        "), above the limit of " +
                        formatBytes(double(limit)) + " (volume.memory_limit; default half the physical memory)");
}

void checkFrameOutput(const std::string& path, int width, int height)
{
    checkOutputPath(path);
    (void)image::frameFormat(path, width, height);
}

} // namespace hamilton::render
