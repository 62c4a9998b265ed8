/// \file exr_output.cpp
/// writeExr (declared in renderer.h): the framebuffer as one multi-channel EXR.
///
/// Layers (output.layers): the channels of the chosen layers, in Channel order,
/// RGBA and albedo half, the others float, whatever the list's order; a subset's
/// pixels are the every-layer file's bit for bit (the same conversion per channel).
///
/// Compression (output.compression, default "rle"). Measured (issue 17) on the
/// 1920×1080 classic frame of tools/bench/scenes/classic.toml (512³, every layer),
/// 2 threads, the write time of the command's summary line, best of 3, two runs on
/// the shared 2-core machine at load average 6–8: `hamilton render SCENE --set
/// render.width=1920 --set render.height=1080 --set output.compression=C --threads 2`:
///
///     compression   write s (run 1, run 2)   file MB
///     zips:1        1.26, 1.54               19.58   (the default before issue 17)
///     zip:1         2.45, 1.62               19.47
///     zips:4        1.98                     19.21
///     zip:4         2.45                     19.10
///     piz           3.87                     19.56
///     rle           0.72, 0.87               20.81
///     none          0.43, 0.54               95.40
///
/// RLE writes in 0.57 of zips:1's time for a file 6 % larger: most of a frame is
/// background (runs of one value in every channel), and zlib at level 1 gains little
/// on the surface's float mantissas. "none" is faster still but 4.9 times larger, so
/// RLE is the fastest lossless choice for its size. OpenEXR compresses blocks on its
/// global thread pool, which we size to TBB's thread count. The float channels go
/// to OpenEXR straight from the framebuffer's planes; the half channels (RGBA,
/// albedo) are converted once, in parallel, into a 14-byte interleaved pixel (the
/// 44-byte buffer of every channel was 91 MB at 1920×1080, and its first touch 6 %
/// of the classic still's CPU), and the whole image goes to one write call. Earlier figures for ZIP
/// (1280×720): one scanline per block (zips) wrote in 0.111 s against zip's 16 lines
/// 0.134 s for a file 1.4 % larger.
/// The file itself is written by image::writeLayers (image/frame_file.h).

#include "image/frame_file.h"
#include "util/error.h"
#include "util/parallel.h"
#include "render/frame_checks.h"
#include "render/renderer.h"

#include <Imath/half.h>

#include <algorithm>
#include <cstring>
#include <vector>

namespace hamilton::render {

namespace {

bool isHalfChannel(int c)
{
    return c <= int(Channel::A) || c == int(Channel::AlbedoR) || c == int(Channel::AlbedoG) ||
           c == int(Channel::AlbedoB);
}

/// The layer a channel belongs to (output.layers).
ExrLayer layerOf(int c)
{
    if (c <= int(Channel::A)) return ExrLayer::Rgba;
    if (c == int(Channel::Z)) return ExrLayer::Z;
    if (c <= int(Channel::NZ)) return ExrLayer::N;
    if (c <= int(Channel::PZ)) return ExrLayer::P;
    if (c <= int(Channel::AlbedoB)) return ExrLayer::Albedo;
    return ExrLayer::Iterations;
}

/// The channels a file holds (output.layers, in Channel order). The float channels
/// are written from the framebuffer's planes as they are; only the half channels are
/// converted, into an interleaved buffer: `offset` is each one's byte offset in
/// its pixel there (unused for float channels), `pixelBytes` that pixel's size.
struct NativeLayout {
    std::vector<int> channels;
    std::vector<std::size_t> offset;
    std::size_t pixelBytes = 0;
    explicit NativeLayout(unsigned layers)
    {
        for (int c = 0; c < kChannelCount; ++c) {
            if (!((layers >> int(layerOf(c))) & 1u)) continue;
            channels.push_back(c);
            offset.push_back(pixelBytes);
            if (isHalfChannel(c)) pixelBytes += sizeof(Imath::half);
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

namespace {

/// The channels of `layout` as the file lists them, into `layers`: the float ones
/// as planes of `fb` (null: a mark, for a header, which asks only which channels
/// come as planes).
void describeChannels(const NativeLayout& layout, const Framebuffer* fb, image::LayeredImage& layers)
{
    static const float kPlaneMark = 0.0f;
    for (std::size_t k = 0; k < layout.channels.size(); ++k) {
        const int c = layout.channels[k];
        if (c == int(Channel::A)) layers.alphaChannel = int(k);
        if (c == int(Channel::Z)) layers.depthChannel = int(k);
        layers.channels.push_back({kChannelNames[c], isHalfChannel(c)});
        layers.planes.push_back(isHalfChannel(c) ? nullptr : fb ? fb->planes[c].data() : &kPlaneMark);
    }
}

/// The file's description of `fb`'s rows (LayerStream::writeRows): the float
/// channels from the planes as they are, the half channels converted (rows in
/// parallel) into the interleaved buffer `scratch`.
image::LayeredImage layersOf(const Framebuffer& fb, const NativeLayout& layout, ExrScratch& scratch)
{
    const std::size_t rowBytes = layout.pixelBytes * std::size_t(fb.width);
    scratch.bytes.resize(rowBytes * std::size_t(fb.height));
    unsigned char* const pixels = scratch.bytes.data();
    const std::size_t channelCount = layout.channels.size();
    tbb::parallel_for(tbb::blocked_range<int>(0, fb.height, 8), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y != r.end(); ++y) {
            unsigned char* row = pixels + rowBytes * std::size_t(y);
            const std::size_t first = fb.index(0, y);
            for (std::size_t k = 0; k < channelCount; ++k) {
                const int c = layout.channels[k];
                if (!isHalfChannel(c)) continue;
                const float* src = fb.planes[c].data() + first;
                unsigned char* dst = row + layout.offset[k];
                for (int x = 0; x < fb.width; ++x, dst += layout.pixelBytes) {
                    const Imath::half h(src[x]);
                    std::memcpy(dst, &h, sizeof h);
                }
            }
        }
    });
    image::LayeredImage layers;
    layers.width = fb.width;
    layers.height = fb.height;
    describeChannels(layout, &fb, layers);
    layers.pixels = pixels;
    return layers;
}

} // namespace

struct ExrStream::Impl {
    NativeLayout layout;
    ExrScratch local;
    ExrScratch& scratch;
    std::unique_ptr<image::LayerStream> stream;
    Impl(unsigned layers, ExrScratch* s) : layout(layers), scratch(s ? *s : local) {}
};

ExrStream::ExrStream(const std::string& path, int width, int height, const OutputSettings& output,
                     const std::vector<std::pair<std::string, std::string>>& stringAttributes, int frame,
                     const std::vector<std::pair<std::string, int>>& lateAttributes, ExrScratch* scratch)
    : mImpl(std::make_unique<Impl>(output.layers, scratch))
{
    if (width <= 0 || height <= 0) throw ValueError("writeExr: empty framebuffer for " + path);
    if (mImpl->layout.channels.empty()) throw ValueError("writeExr: no layers to write to " + path);
    image::LayeredImage header;
    header.width = width;
    header.height = height;
    describeChannels(mImpl->layout, nullptr, header);
    header.compression = output.compression;
    header.threads = exrThreads();
    header.ints = {{"hamilton:frame", frame}};
    for (const auto& [key, value] : stringAttributes) header.strings.emplace_back("hamilton:" + key, value);
    std::vector<std::pair<std::string, int>> late;
    for (const auto& [key, spaces] : lateAttributes) late.emplace_back("hamilton:" + key, spaces);
    mImpl->stream = std::make_unique<image::LayerStream>(path, header, std::move(late));
}

ExrStream::~ExrStream() = default;

void ExrStream::write(const Framebuffer& band, int y0)
{
    mImpl->stream->writeRows(layersOf(band, mImpl->layout, mImpl->scratch), y0);
}

void ExrStream::finish(const std::vector<std::pair<std::string, std::string>>& lateValues)
{
    std::vector<std::pair<std::string, std::string>> values;
    for (const auto& [key, value] : lateValues) values.emplace_back("hamilton:" + key, value);
    mImpl->stream->finish(values);
}

void writeExr(const std::string& path, const Framebuffer& fb, const OutputSettings& output,
              const std::vector<std::pair<std::string, std::string>>& stringAttributes, int frame,
              ExrScratch* scratch)
{
    if (fb.width <= 0 || fb.height <= 0) throw ValueError("writeExr: empty framebuffer for " + path);
    ExrStream stream(path, fb.width, fb.height, output, stringAttributes, frame, {}, scratch);
    stream.write(fb, 0);
    stream.finish();
}

void writeExr(const std::string& path, const Framebuffer& fb,
              const std::vector<std::pair<std::string, std::string>>& stringAttributes, int frame,
              ExrScratch* scratch)
{
    writeExr(path, fb, OutputSettings{}, stringAttributes, frame, scratch);
}

std::size_t exrPixelBytes()
{
    static const std::size_t bytes = NativeLayout(kAllExrLayers).pixelBytes; // every layer: an upper bound
    return bytes;
}

} // namespace hamilton::render
