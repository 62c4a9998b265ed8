#include "render/frame_checks.h"

#include "fractal/volume.h"
#include "render/framebuffer.h"
#include "util/error.h"
#include "util/atomic_file.h"
#include "util/format.h"
#include "image/encode.h"

#include <algorithm>

namespace hamilton::render {

std::size_t frameMemoryBytes(int width, int height)
{
    const std::size_t pixels = std::size_t(std::max(width, 0)) * std::size_t(std::max(height, 0));
    return pixels * (kChannelCount * sizeof(float) + exrPixelBytes());
}

void checkFrameMemory(const FrameParams& params)
{
    const RenderSettings& rs = params.render;
    const std::size_t bytes = frameMemoryBytes(rs.width, rs.height);
    const std::size_t limit = fractal::memoryLimitBytes(params.volume);
    if (bytes <= limit) return;
    throw ResourceError("render: a " + std::to_string(rs.width) + "x" + std::to_string(rs.height) +
                        " frame needs about " + formatBytes(double(bytes)) + " (" +
                        std::to_string(kChannelCount * sizeof(float) + exrPixelBytes()) +
                        " bytes per pixel: the framebuffer's layers and the EXR buffer), above the limit of " +
                        formatBytes(double(limit)) + " (volume.memory_limit; default half the physical memory)");
}

void checkFrameOutput(const std::string& path, int width, int height)
{
    checkOutputPath(path);
    (void)image::frameFormat(path, width, height);
}

} // namespace hamilton::render
