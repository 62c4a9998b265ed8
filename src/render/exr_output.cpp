/// \file exr_output.cpp
/// The EXR layout (exr_output.h): a subset of layers is the every-layer file's
/// pixels bit for bit (the same conversion per channel). The float channels go to
/// OpenEXR straight from the framebuffer's planes; only the half channels (RGBA,
/// albedo) are converted, in parallel, into an interleaved pixel of the half
/// channels alone, so the frame is never copied whole in every channel's type.
/// OpenEXR compresses blocks on its global thread pool, sized to TBB's thread
/// count. Why RLE is the default compression: docs/DESIGN.md §6 ("EXR output").

#include "image/frame_file.h"
#include "util/error.h"
#include "util/parallel.h"
#include "render/exr_output.h"

#include <Imath/half.h>

#include <algorithm>
#include <cstring>
#include <vector>

namespace hamilton::render {

namespace {

bool isHalfChannel(int c)
{
    return c <= int(Channel::A) || c == int(Channel::AlbedoR) || c == int(Channel::AlbedoG) ||
           c == int(Channel::AlbedoB) || c >= int(Channel::RawR);
}

/// The layer a channel belongs to (output.layers).
ExrLayer layerOf(int c)
{
    if (c <= int(Channel::A)) return ExrLayer::Rgba;
    if (c == int(Channel::Z)) return ExrLayer::Z;
    if (c <= int(Channel::NZ)) return ExrLayer::N;
    if (c <= int(Channel::PZ)) return ExrLayer::P;
    if (c <= int(Channel::AlbedoB)) return ExrLayer::Albedo;
    if (c == int(Channel::Iterations)) return ExrLayer::Iterations;
    return ExrLayer::Raw;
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
                     const std::vector<std::pair<std::string, int>>& lateAttributes, ExrScratch* scratch,
                     bool denoised)
    : mImpl(std::make_unique<Impl>(denoised ? output.layers : output.layers & ~(1u << int(ExrLayer::Raw)), scratch))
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
    ExrStream stream(path, fb.width, fb.height, output, stringAttributes, frame, {}, scratch, fb.denoised);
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
    // Every layer but the raw one (denoisePixelBytes counts it): an upper bound.
    static const std::size_t bytes = NativeLayout(kAllExrLayers & ~(1u << int(ExrLayer::Raw))).pixelBytes;
    return bytes;
}

} // namespace hamilton::render
