#include "image/image_io.h"

#include "util/atomic_file.h"
#include "util/error.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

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
    std::error_code ec;
    if (!std::filesystem::exists(path, ec))
        throw IoError("cannot read '" + path + "': no such file");
    if (std::filesystem::is_directory(path, ec))
        throw IoError("cannot read '" + path + "': is a directory");
    auto input = OIIO::ImageInput::open(path);
    if (!input) {
        std::string reason = OIIO::geterror();
        if (reason.empty()) reason = "not an image OpenImageIO can read";
        throw IoError("cannot read '" + path + "': " + reason);
    }
    const OIIO::ImageSpec& spec = input->spec();
    FloatImage image;
    image.width = spec.width;
    image.height = spec.height;
    for (int c = 0; c < spec.nchannels; ++c) {
        std::string name = c < int(spec.channelnames.size()) ? spec.channelnames[c] : "";
        if (name.empty()) name = "channel" + std::to_string(c);
        image.channels.push_back(name);
    }
    image.pixels.resize(image.pixelCount() * image.channels.size());
    if (!input->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data())) {
        std::string reason = input->geterror();
        if (reason.empty()) reason = "read failed";
        throw IoError("cannot read '" + path + "': " + reason);
    }
    input->close();
    return image;
}

void writeImage(const FloatImage& image, const std::string& path)
{
    AtomicOutput out(path);
    auto output = OIIO::ImageOutput::create(path);
    if (!output) throw IoError("cannot write '" + path + "': " + OIIO::geterror());
    const std::string format = output->format_name();
    const bool isExr = format == "openexr";
    OIIO::ImageSpec spec(image.width, image.height, image.channelCount(),
                         isExr ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
    spec.channelnames = image.channels;
    spec.alpha_channel = image.channelIndex("A");
    if (isExr) spec.attribute("compression", "zip");
    spec.attribute("Software", "hamilton diff");
    std::vector<float> clamped;
    const float* data = image.pixels.data();
    if (!isExr) {
        clamped.resize(image.pixels.size());
        std::transform(image.pixels.begin(), image.pixels.end(), clamped.begin(), [](float v) {
            return std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : (v > 0 ? 1.0f : 0.0f);
        });
        data = clamped.data();
    }
    if (!output->open(out.temporaryPath(), spec) ||
        !output->write_image(OIIO::TypeDesc::FLOAT, data) || !output->close())
        out.fail(output->geterror());
    // Some writers (PNG through libpng) do not see a failed write(2): a full disk
    // leaves a short file and no error. The file must read back before it counts.
    auto check = OIIO::ImageInput::open(out.temporaryPath());
    std::vector<float> back(image.pixels.size());
    if (!check || check->spec().width != image.width || check->spec().height != image.height ||
        check->spec().nchannels != image.channelCount() ||
        !check->read_image(0, 0, 0, image.channelCount(), OIIO::TypeDesc::FLOAT, back.data())) {
        const std::string reason = check ? check->geterror() : OIIO::geterror();
        out.fail("the file written does not read back (" + reason + ")");
    }
    check->close();
    out.commit();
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
    // OIIO 2.4's PNG writer accepts an in-memory IOProxy.
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput proxy(bytes);
    auto output = OIIO::ImageOutput::create("png");
    if (!output) throw IoError("cannot encode PNG: " + OIIO::geterror());
    OIIO::ImageSpec spec(image.width, image.height, image.channelCount(), OIIO::TypeDesc::UINT8);
    spec.channelnames = image.channels;
    OIIO::Filesystem::IOProxy* proxyPtr = &proxy;
    spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxyPtr);
    std::vector<float> clamped(image.pixels.size());
    std::transform(image.pixels.begin(), image.pixels.end(), clamped.begin(), [](float v) {
        return std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : (v > 0 ? 1.0f : 0.0f);
    });
    if (!output->open("memory.png", spec) ||
        !output->write_image(OIIO::TypeDesc::FLOAT, clamped.data()) || !output->close())
        throw IoError("cannot encode PNG: " + output->geterror());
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
