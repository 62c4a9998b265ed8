#include "render/frame_checks.h"

#include "fractal/volume.h"
#include "render/framebuffer.h"
#include "util/error.h"
#include "util/atomic_file.h"
#include "util/format.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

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

void checkFrameOutput(const std::string& path)
{
    checkOutputPath(path);
    const std::string ext = std::filesystem::path(path).extension().string();
    std::string lower(ext);
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (lower != ".exr")
        throw IoError("cannot write '" + path + "': frames are written as OpenEXR (.exr), the one format that holds "
                      "every layer; got " + (ext.empty() ? std::string("no extension") : "'" + ext + "'") +
                      " (write .exr, then e.g. oiiotool FRAME.exr --ch R,G,B,A --colorconvert linear sRGB -o "
                      "FRAME.png)");
}

} // namespace hamilton::render
