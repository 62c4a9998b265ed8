#include "render/frame_checks.h"

#include "fractal/volume.h"
#include "render/denoise.h"
#include "render/exr_output.h"
#include "render/framebuffer.h"
#include "render/renderer.h"
#include "util/error.h"
#include "util/atomic_file.h"
#include "util/format.h"
#include "image/encode.h"

#include <algorithm>
#include <string>
#include <vector>

namespace hamilton::render {

namespace {

std::size_t bytesPerPixel(bool adaptive, bool denoised)
{
    return kFrameChannelCount * sizeof(float) + exrPixelBytes() + (adaptive ? adaptivePixelBytes() : 0) +
           (denoised ? denoisePixelBytes() : 0);
}

} // namespace

bool isStreamedFrame(const FrameParams& params, const image::FrameFormat& format, bool withPreview)
{
    return !withPreview && !usesAdaptiveSampling(params.render) && !params.render.denoise &&
           format.encoding == image::Encoding::Layers;
}

std::size_t frameMemoryBytes(int width, int height, bool adaptive, bool streamed, bool denoised)
{
    const int rows = streamed ? std::min(height, kStreamBandRows) : height;
    const std::size_t pixels = std::size_t(std::max(width, 0)) * std::size_t(std::max(rows, 0));
    return pixels * bytesPerPixel(adaptive && !streamed, denoised && !streamed);
}

void checkFrameMemory(const FrameParams& params, bool streamed)
{
    const RenderSettings& rs = params.render;
    const bool adaptive = usesAdaptiveSampling(rs) && !streamed;
    const bool denoised = rs.denoise && !streamed;
    const std::size_t bytes = frameMemoryBytes(rs.width, rs.height, adaptive, streamed, denoised);
    std::vector<std::string> parts{"the framebuffer's layers", "the EXR buffer"};
    if (adaptive) parts.push_back("adaptive sampling's sums");
    if (denoised) parts.push_back("the denoiser's planes");
    std::string holders = parts[0];
    for (std::size_t k = 1; k < parts.size(); ++k) holders += (k + 1 == parts.size() ? " and " : ", ") + parts[k];
    const std::size_t limit = fractal::memoryLimitBytes(params.volume);
    if (bytes <= limit) return;
    throw ResourceError("render: a " + std::to_string(rs.width) + "x" + std::to_string(rs.height) +
                        (streamed ? " frame, streamed " + std::to_string(kStreamBandRows) + " rows at a time," : " frame") +
                        " needs about " + formatBytes(double(bytes)) + " (" +
                        std::to_string(bytesPerPixel(adaptive, denoised)) + " bytes per pixel: " + holders +
                        "), above the limit of " +
                        formatBytes(double(limit)) + " (volume.memory_limit; default half the physical memory)");
}

image::FrameFormat checkFrameOutput(const std::string& path, int width, int height)
{
    checkOutputTarget(path, OutputKind::Image);
    return image::frameFormat(path, width, height);
}

} // namespace hamilton::render
