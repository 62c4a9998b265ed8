/// \file module.cpp
/// libhamilton_oiio.so: the OpenImageIO operations of src/image, opened with
/// dlopen on first use (image/oiio_door.h says why). Plain codec: every function
/// catches what OpenImageIO throws and returns the reason as text.

#include "image/oiio_door.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <exception>
#include <memory>

namespace {

using hamilton::image::FloatImage;
using namespace hamilton::image::oiio;

std::string lastError(const std::string& fallback)
{
    std::string reason = OIIO::geterror();
    return reason.empty() ? fallback : reason;
}

template <class F>
std::string guarded(F&& f)
{
    try {
        return f();
    } catch (const std::exception& e) {
        return std::string("OpenImageIO failed: ") + e.what();
    } catch (...) {
        return "OpenImageIO failed";
    }
}

OIIO::TypeDesc typeOf(PixelType t)
{
    switch (t) {
    case PixelType::UInt8: return OIIO::TypeDesc::UINT8;
    case PixelType::UInt16: return OIIO::TypeDesc::UINT16;
    case PixelType::Half: return OIIO::TypeDesc::HALF;
    case PixelType::Float: break;
    }
    return OIIO::TypeDesc::FLOAT;
}

void fillHeader(const OIIO::ImageSpec& spec, const char* format, Header& header)
{
    header.width = spec.width;
    header.height = spec.height;
    header.channels.clear();
    for (int c = 0; c < spec.nchannels; ++c) {
        std::string name = c < int(spec.channelnames.size()) ? spec.channelnames[c] : "";
        header.channels.push_back(name.empty() ? "channel" + std::to_string(c) : name);
    }
    header.format = format;
    header.floating = spec.format.is_floating_point();
    header.attributes.clear();
    for (const OIIO::ParamValue& p : spec.extra_attribs) {
        if (p.type() == OIIO::TypeDesc::STRING) {
            header.attributes.emplace_back(p.name().string(), p.get_string());
        } else if (p.type() == OIIO::TypeDesc::INT) {
            header.attributes.emplace_back(p.name().string(), std::to_string(p.get_int()));
        } else if (p.type() == OIIO::TypeDesc::FLOAT) {
            char buffer[32];
            std::snprintf(buffer, sizeof buffer, "%.9g", double(p.get_float()));
            header.attributes.emplace_back(p.name().string(), buffer);
        }
    }
}

OIIO::ImageSpec specOf(const WriteSpec& w)
{
    OIIO::ImageSpec spec(w.width, w.height, int(w.channels.size()), typeOf(w.type));
    spec.channelnames = w.channels;
    spec.alpha_channel = w.alphaChannel;
    for (const auto& [key, value] : w.ints) spec.attribute(key, value);
    for (const auto& [key, value] : w.strings) spec.attribute(key, value);
    return spec;
}

std::string writerFor(const std::string& path, std::string& format, bool& alpha)
{
    return guarded([&]() -> std::string {
        std::unique_ptr<OIIO::ImageOutput> writer = OIIO::ImageOutput::create(path);
        if (!writer) return lastError("no writer");
        format = writer->format_name();
        alpha = writer->supports("alpha");
        return "";
    });
}

std::string readHeader(const std::string& path, Header& header)
{
    return guarded([&]() -> std::string {
        std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path);
        if (!in) return lastError("not an image OpenImageIO can read");
        fillHeader(in->spec(), in->format_name(), header);
        in->close();
        return "";
    });
}

std::string readPixels(const std::string& path, FloatImage& image, Header& header)
{
    return guarded([&]() -> std::string {
        std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path);
        if (!in) return lastError("not an image OpenImageIO can read");
        const OIIO::ImageSpec& spec = in->spec();
        fillHeader(spec, in->format_name(), header);
        image.width = spec.width;
        image.height = spec.height;
        image.channels = header.channels;
        image.pixels.assign(image.pixelCount() * image.channels.size(), 0.0f);
        if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data())) {
            std::string reason = in->geterror();
            return reason.empty() ? "read failed" : reason;
        }
        in->close();
        return "";
    });
}

std::string write(const std::string& path, const WriteSpec& w, const float* pixels)
{
    return guarded([&]() -> std::string {
        std::unique_ptr<OIIO::ImageOutput> writer = OIIO::ImageOutput::create(path);
        if (!writer) return lastError("no writer");
        if (!writer->open(path, specOf(w)) || !writer->write_image(OIIO::TypeDesc::FLOAT, pixels) ||
            !writer->close())
            return writer->geterror();
        return "";
    });
}

std::string encode(const std::string& format, const WriteSpec& w, const float* pixels,
                   std::vector<unsigned char>& bytes)
{
    return guarded([&]() -> std::string {
        // In memory, so that no codec writes to a disk (or a file that a size
        // limit cuts short) itself.
        OIIO::Filesystem::IOVecOutput proxy(bytes);
        std::unique_ptr<OIIO::ImageOutput> writer = OIIO::ImageOutput::create(format);
        if (!writer) return lastError("no " + format + " writer");
        // Without it the writer would ignore the proxy and write a file "memory.FORMAT".
        if (!writer->supports("ioproxy")) return "OpenImageIO's " + format + " writer cannot encode to memory";
        OIIO::ImageSpec spec = specOf(w);
        OIIO::Filesystem::IOProxy* proxyPtr = &proxy;
        spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxyPtr);
        if (!writer->open("memory." + format, spec) || !writer->write_image(OIIO::TypeDesc::FLOAT, pixels) ||
            !writer->close())
            return writer->geterror();
        return "";
    });
}

OIIO::ImageBuf bufferOf(const FloatImage& image)
{
    OIIO::ImageBuf buffer(OIIO::ImageSpec(image.width, image.height, image.channelCount(), OIIO::TypeDesc::FLOAT));
    buffer.set_pixels(OIIO::ROI(0, image.width, 0, image.height, 0, 1, 0, image.channelCount()),
                      OIIO::TypeDesc::FLOAT, image.pixels.data());
    return buffer;
}

void copyOut(const OIIO::ImageBuf& buffer, int width, int height, int channels, FloatImage& out)
{
    out.width = width;
    out.height = height;
    out.pixels.assign(std::size_t(width) * std::size_t(height) * std::size_t(channels), 0.0f);
    buffer.get_pixels(OIIO::ROI(0, width, 0, height, 0, 1, 0, channels), OIIO::TypeDesc::FLOAT, out.pixels.data());
}

std::string resize(const FloatImage& in, int width, int height, const std::string& filter, FloatImage& out)
{
    return guarded([&]() -> std::string {
        const OIIO::ImageBuf source = bufferOf(in);
        OIIO::ImageBuf scaled;
        if (!OIIO::ImageBufAlgo::resize(scaled, source, filter, 0.0f,
                                        OIIO::ROI(0, width, 0, height, 0, 1, 0, in.channelCount())))
            return "resize failed: " + scaled.geterror();
        out.channels = in.channels;
        copyOut(scaled, width, height, in.channelCount(), out);
        return "";
    });
}

std::string colorMap(const std::vector<float>& values, int width, int height, const std::string& map,
                      FloatImage& out)
{
    return guarded([&]() -> std::string {
        OIIO::ImageBuf grey(OIIO::ImageSpec(width, height, 1, OIIO::TypeDesc::FLOAT));
        grey.set_pixels(OIIO::ROI(0, width, 0, height, 0, 1, 0, 1), OIIO::TypeDesc::FLOAT, values.data());
        const OIIO::ImageBuf colors = OIIO::ImageBufAlgo::color_map(grey, 0, map);
        if (colors.has_error()) return colors.geterror();
        out.channels = {"R", "G", "B"};
        copyOut(colors, width, height, 3, out);
        return "";
    });
}

std::string drawText(FloatImage& image, int x, int y, const std::string& text, int size, const std::string& font,
                     const float color[3])
{
    return guarded([&]() -> std::string {
        OIIO::ImageBuf buffer = bufferOf(image);
        if (!OIIO::ImageBufAlgo::render_text(buffer, x, y, text, size, font, {color, 3},
                                             OIIO::ImageBufAlgo::TextAlignX::Left,
                                             OIIO::ImageBufAlgo::TextAlignY::Baseline))
            return buffer.geterror();
        copyOut(buffer, image.width, image.height, image.channelCount(), image);
        return "";
    });
}

const Door kDoor = [] {
    Door d;
    d.writerFor = writerFor;
    d.readHeader = readHeader;
    d.readPixels = readPixels;
    d.write = write;
    d.encode = encode;
    d.resize = resize;
    d.colorMap = colorMap;
    d.drawText = drawText;
    return d;
}();

} // namespace

extern "C" __attribute__((visibility("default"))) const Door* hamilton_oiio_door() { return &kDoor; }
