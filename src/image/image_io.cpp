#include "image/image_io.h"

#include "image/oiio_door.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/input_file.h"
#include "util/printable.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace hamilton::image {

FloatImage::FloatImage(int w, int h, std::vector<std::string> names, float fill)
    : width(w), height(h), channels(std::move(names)),
      pixels(size_t(w) * size_t(h) * channels.size(), fill)
{
}

int FloatImage::channelIndex(const std::string& name) const
{
    for (size_t i = 0; i < channels.size(); ++i)
        if (channels[i] == name) return int(i);
    return -1;
}

std::ostream& operator<<(std::ostream& os, const FloatImage& image)
{
    os << image.width << "x" << image.height << " ";
    for (size_t i = 0; i < image.channels.size(); ++i) os << (i ? "," : "") << image.channels[i];
    return os;
}

FloatImage readImage(const std::string& path)
{
    requireRegularFile(path);  // before anything opens it: a FIFO would block
    FloatImage image;
    oiio::Header header;
    const std::string failure = oiio::readPixelsWithin(path, image, header);
    if (!failure.empty()) throw IoError("cannot read " + quotedName(path) + ": " + failure);
    return image;
}

ImageSize readImageSize(const std::string& path)
{
    requireRegularFile(path);
    oiio::Header header;
    if (const std::string failure = oiio::door().readHeader(path, header); !failure.empty())
        throw IoError("cannot read " + quotedName(path) + ": " + failure);
    return {header.width, header.height};
}

namespace {

/// Values clamped to [0, 1] for an integer format (NaN to 0, infinities to 0 or 1).
std::vector<float> clampedValues(const std::vector<float>& values)
{
    std::vector<float> clamped(values.size());
    std::transform(values.begin(), values.end(), clamped.begin(), [](float v) {
        return std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : (v > 0 ? 1.0f : 0.0f);
    });
    return clamped;
}

} // namespace

void writeImage(const FloatImage& image, const std::string& path)
{
    AtomicOutput out(path, OutputKind::Image);
    const oiio::Door& door = oiio::door();
    std::string format;
    bool alpha = false;
    if (const std::string failure = door.writerFor(path, format, alpha); !failure.empty())
        throw IoError("cannot write " + quotedName(path) + ": " + failure);
    const bool isExr = format == "openexr";
    oiio::WriteSpec spec;
    spec.width = image.width;
    spec.height = image.height;
    spec.channels = image.channels;
    spec.alphaChannel = image.channelIndex("A");
    spec.type = isExr ? oiio::PixelType::Float : oiio::PixelType::UInt8;
    if (isExr) spec.strings.emplace_back("compression", "zip");
    spec.strings.emplace_back("Software", "hamilton diff");
    const std::vector<float> clamped = isExr ? std::vector<float>() : clampedValues(image.pixels);
    oiio::writeChecked(out, spec, isExr ? image.pixels.data() : clamped.data());
}

float srgbEncode(float linear)
{
    const float v = std::clamp(linear, 0.0f, 1.0f);
    if (v >= 1.0f) return 1.0f;  // 1.055 - 0.055 rounds below 1 in float
    return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

FloatImage displayImage(const FloatImage& image)
{
    FloatImage out(image.width, image.height, {"R", "G", "B"});
    int src[3] = {image.channelIndex("R"), image.channelIndex("G"), image.channelIndex("B")};
    if (src[0] < 0 || src[1] < 0 || src[2] < 0) src[0] = src[1] = src[2] = 0;
    if (image.channelCount() == 0) return out;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x)
            for (int c = 0; c < 3; ++c) {
                const float v = image.at(x, y, src[c]);
                out.at(x, y, c) = srgbEncode(std::isfinite(v) ? v : (v > 0 ? 1.0f : 0.0f));
            }
    return out;
}

FloatImage shrinkToWidth(const FloatImage& image, int maxWidth)
{
    if (image.width <= maxWidth || maxWidth <= 0) return image;
    const int factor = (image.width + maxWidth - 1) / maxWidth;
    FloatImage out(image.width / factor, std::max(1, image.height / factor), image.channels);
    const int n = image.channelCount();
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x)
            for (int c = 0; c < n; ++c) {
                double sum = 0;
                int count = 0;
                for (int j = 0; j < factor && y * factor + j < image.height; ++j)
                    for (int i = 0; i < factor; ++i, ++count)
                        sum += image.at(x * factor + i, y * factor + j, c);
                out.at(x, y, c) = float(sum / std::max(count, 1));
            }
    return out;
}

std::vector<unsigned char> encodePng(const FloatImage& image)
{
    oiio::WriteSpec spec;
    spec.width = image.width;
    spec.height = image.height;
    spec.channels = image.channels;
    spec.type = oiio::PixelType::UInt8;
    std::vector<unsigned char> bytes;
    const std::vector<float> clamped = clampedValues(image.pixels);
    if (const std::string failure = oiio::door().encode("png", spec, clamped.data(), bytes); !failure.empty())
        throw IoError("cannot encode PNG: " + failure);
    return bytes;
}

std::string base64Encode(const std::vector<unsigned char>& bytes)
{
    static const char kAlphabet[] =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    size_t i = 0;
    for (; i + 2 < bytes.size(); i += 3) {
        const unsigned v = (unsigned(bytes[i]) << 16) | (unsigned(bytes[i + 1]) << 8) | bytes[i + 2];
        out += kAlphabet[(v >> 18) & 63];
        out += kAlphabet[(v >> 12) & 63];
        out += kAlphabet[(v >> 6) & 63];
        out += kAlphabet[v & 63];
    }
    if (i < bytes.size()) {
        unsigned v = unsigned(bytes[i]) << 16;
        if (i + 1 < bytes.size()) v |= unsigned(bytes[i + 1]) << 8;
        out += kAlphabet[(v >> 18) & 63];
        out += kAlphabet[(v >> 12) & 63];
        out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
        out += '=';
    }
    return out;
}

} // namespace hamilton::image
