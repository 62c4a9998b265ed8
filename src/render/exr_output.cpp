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

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/parallel.h"
#include "render/frame_checks.h"
#include "render/renderer.h"

#include <OpenImageIO/imageio.h>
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

/// Sizes OpenEXR's compression pool to the threads TBB may use now (`--threads`).
/// OIIO applies "exr_threads" when an EXR ImageOutput is created.
void setExrThreads()
{
    // The global_control limit (`--threads`), which the arena's size does not reflect.
    const int threads = std::max(1, std::min(threadCount(), tbb::this_task_arena::max_concurrency()));
    int current = 0;
    if (!OIIO::getattribute("exr_threads", current) || current != threads)
        OIIO::attribute("exr_threads", threads);
}

} // namespace

void writeExr(const std::string& path, const Framebuffer& fb,
              const std::vector<std::pair<std::string, std::string>>& stringAttributes, int frame,
              ExrScratch* scratch)
{
    if (fb.width <= 0 || fb.height <= 0)
        throw ValueError("writeExr: empty framebuffer for " + path);
    OIIO::ImageSpec spec(fb.width, fb.height, kChannelCount, OIIO::TypeDesc::FLOAT);
    spec.channelnames.clear();
    spec.channelformats.clear();
    for (int c = 0; c < kChannelCount; ++c) {
        spec.channelnames.emplace_back(kChannelNames[c]);
        spec.channelformats.push_back(isHalfChannel(c) ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
    }
    spec.alpha_channel = int(Channel::A);
    spec.z_channel = int(Channel::Z);
    spec.attribute("compression", kCompression);
    spec.attribute("oiio:ColorSpace", "Linear");
    spec.attribute("hamilton:frame", frame);
    for (const auto& [key, value] : stringAttributes) spec.attribute("hamilton:" + key, value);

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

    setExrThreads();
    AtomicOutput out(path);
    std::unique_ptr<OIIO::ImageOutput> writer = OIIO::ImageOutput::create(out.temporaryPath());
    if (!writer) out.fail(OIIO::geterror());
    if (!writer->open(out.temporaryPath(), spec)) out.fail(writer->geterror());
    // Native data (TypeDesc::UNKNOWN): no conversion; all scanlines in one call.
    if (!writer->write_scanlines(0, fb.height, 0, OIIO::TypeDesc::UNKNOWN, pixels)) out.fail(writer->geterror());
    if (!writer->close()) out.fail(writer->geterror());
    writer.reset();
    out.commit();
}

} // namespace hamilton::render

namespace hamilton::render {

std::size_t exrPixelBytes()
{
    static const NativeLayout layout;
    return layout.pixelBytes;
}

} // namespace hamilton::render
