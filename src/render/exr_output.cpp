/// \file exr_output.cpp
/// writeExr (declared in renderer.h): the framebuffer as one multi-channel EXR.
///
/// Cost. ZIP compression (zlib) dominates: OpenEXR compresses blocks on its global
/// thread pool, which we size to TBB's thread count (OIIO "exr_threads").
/// The planes are interleaved once, in parallel, straight into the file's per-channel
/// types (half or float), so OIIO hands the buffer to OpenEXR without a conversion
/// pass, and the whole image goes to one write_scanlines call. The zlib level is 1
/// (OIIO's default for OpenEXR ≥ 3.1.3 is 4): on these channels it compresses
/// about as well (most bytes are float mantissas) in well under half the time.
/// The blocks are single scanlines (OpenEXR's ZIPS_COMPRESSION, Nuke's "Zip (1
/// scanline)") rather than ZIP_COMPRESSION's 16: a 1280x720 frame of our 15 channels
/// writes in 0.111 s instead of 0.134 s here (a 59 KB block stays in cache through
/// the byte split, the predictor and zlib) for a file 1.4 % larger, and scanline
/// readers (Nuke) decode no more than the line they ask for.
/// The file itself is written by image::writeLayers (src/image holds every
/// OpenImageIO call).

#include "image/frame_file.h"
#include "util/error.h"
#include "util/parallel.h"
#include "render/frame_checks.h"
#include "render/renderer.h"

#include <Imath/half.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <memory>

namespace hamilton::render {

namespace {

constexpr const char* kCompression = "zips:1";

bool isHalfChannel(int c)
{
    return c <= int(Channel::A) || c == int(Channel::AlbedoR) || c == int(Channel::AlbedoG) ||
           c == int(Channel::AlbedoB);
}

/// Byte offset of each channel inside an interleaved native pixel, and the pixel size.
struct NativeLayout {
    std::array<std::size_t, kChannelCount> offset{};
    std::size_t pixelBytes = 0;
    NativeLayout()
    {
        for (int c = 0; c < kChannelCount; ++c) {
            offset[c] = pixelBytes;
            pixelBytes += isHalfChannel(c) ? sizeof(Imath::half) : sizeof(float);
        }
    }
};

/// The threads TBB may use now (`--threads`): OpenEXR's compression pool size.
int exrThreads()
{
    // The global_control limit (`--threads`), which the arena's size does not reflect.
    return std::max(1, std::min(threadCount(), tbb::this_task_arena::max_concurrency()));
}

} // namespace

void writeExr(const std::string& path, const Framebuffer& fb,
              const std::vector<std::pair<std::string, std::string>>& stringAttributes, int frame,
              ExrScratch* scratch)
{
    if (fb.width <= 0 || fb.height <= 0)
        throw ValueError("writeExr: empty framebuffer for " + path);
    // Interleave the planes in the file's own types (rows in parallel).
    static const NativeLayout layout;
    ExrScratch local;
    ExrScratch& buffer = scratch ? *scratch : local;
    const std::size_t rowBytes = layout.pixelBytes * std::size_t(fb.width);
    buffer.bytes.resize(rowBytes * std::size_t(fb.height));
    unsigned char* const pixels = buffer.bytes.data();
    tbb::parallel_for(tbb::blocked_range<int>(0, fb.height, 8), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y != r.end(); ++y) {
            unsigned char* row = pixels + rowBytes * std::size_t(y);
            const std::size_t first = fb.index(0, y);
            for (int c = 0; c < kChannelCount; ++c) {
                const float* src = fb.planes[c].data() + first;
                unsigned char* dst = row + layout.offset[c];
                if (isHalfChannel(c)) {
                    for (int x = 0; x < fb.width; ++x, dst += layout.pixelBytes) {
                        const Imath::half h(src[x]);
                        std::memcpy(dst, &h, sizeof h);
                    }
                } else {
                    for (int x = 0; x < fb.width; ++x, dst += layout.pixelBytes)
                        std::memcpy(dst, src + x, sizeof(float));
                }
            }
        }
    });

    image::LayeredImage layers;
    layers.width = fb.width;
    layers.height = fb.height;
    for (int c = 0; c < kChannelCount; ++c) layers.channels.push_back({kChannelNames[c], isHalfChannel(c)});
    layers.alphaChannel = int(Channel::A);
    layers.depthChannel = int(Channel::Z);
    layers.pixels = pixels;
    layers.compression = kCompression;
    layers.threads = exrThreads();
    layers.ints = {{"hamilton:frame", frame}};
    for (const auto& [key, value] : stringAttributes) layers.strings.emplace_back("hamilton:" + key, value);
    image::writeLayers(path, layers);
}

} // namespace hamilton::render

namespace hamilton::render {

std::size_t exrPixelBytes()
{
    static const NativeLayout layout;
    return layout.pixelBytes;
}

} // namespace hamilton::render
