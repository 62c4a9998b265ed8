#include "image/encode.h"

#include "image/image_io.h"
#include "image/oiio_door.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/path.h"
#include "util/printable.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <memory>

namespace hamilton::image {

namespace {

[[noreturn]] void refuse(const std::string& path, const std::string& reason)
{
    throw IoError("cannot write " + quotedName(path) + ": " + reason);
}

constexpr const char* kWorking = ".exr (every layer), .png, .jpg, .tif, .hdr, .tga, .webp, .bmp";

} // namespace

FrameFormat frameFormat(const std::string& path, int width, int height)
{
    const std::string ext = lowerExtension(path);
    // "f.0001" (a pattern "f.####" without extension) has none either.
    if (ext.find_first_not_of(".0123456789") == std::string::npos) refuse(path, std::string("no extension to choose the format by; write one of ") + kWorking);
    FrameFormat f;
    bool alpha = false;
    // EXR frames are written with OpenEXR (frame_file.h): no need to open OpenImageIO.
    if (ext == ".exr") f.format = "openexr";
    else if (!oiio::door().writerFor(path, f.format, alpha).empty())
        refuse(path, "OpenImageIO has no writer for '" + ext + "'; write one of " + kWorking);
    if (f.format == "openexr") {
        f.encoding = Encoding::Layers;
        f.bits = 32;
        f.alpha = true;
        return f;
    }
    if (f.format == "zfile" || f.format == "null" || f.format == "term")
        refuse(path, "the " + f.format + " format cannot hold a color picture; write one of " + kWorking);
    if (f.format == "gif" || f.format == "ico")
        refuse(path, "the " + f.format + " format stores a reduced palette or small icons only; write one of " +
                         kWorking);
    if ((f.format == "jpeg" || f.format == "webp") && (width > 65535 || height > 65535))
        refuse(path, std::to_string(width) + "x" + std::to_string(height) + " is larger than " + f.format +
                         " stores (65535 pixels a side); write .png, .tif or .exr");
    if (f.format == "hdr") {
        f.encoding = Encoding::Linear;
        f.bits = 32;
        f.alpha = false;
        return f;
    }
    f.encoding = Encoding::Display;
    f.bits = f.format == "tiff" ? 16 : 8;
    f.alpha = alpha && f.format != "jpeg" && f.format != "bmp";
    return f;
}

float filmicTone(float x)
{
    if (!(x > 0)) return 0.0f;
    if (std::isinf(x)) return 2.51f / 2.43f;
    const double v = x;
    return float(v * (2.51 * v + 0.03) / (v * (2.43 * v + 0.59) + 0.14));
}

float displayValue(float linear, View view)
{
    const float v = view == View::Filmic ? filmicTone(linear) : linear;
    return srgbEncode(std::clamp(std::isnan(v) ? 0.0f : v, 0.0f, 1.0f));
}

void writeBeauty(const std::string& path, const Beauty& beauty, const BeautySettings& settings)
{
    if (beauty.width <= 0 || beauty.height <= 0) refuse(path, "empty image");
    const FrameFormat format = frameFormat(path, beauty.width, beauty.height);

    // The linear, premultiplied beauty as one RGBA float buffer.
    const oiio::Door& door = oiio::door();
    FloatImage linear;
    linear.width = beauty.width;
    linear.height = beauty.height;
    linear.channels = {"R", "G", "B", "A"};
    linear.pixels.resize(std::size_t(beauty.width) * std::size_t(beauty.height) * 4);
    for (std::size_t i = 0, n = linear.pixels.size() / 4; i < n; ++i)
        for (int c = 0; c < 4; ++c) linear.pixels[4 * i + std::size_t(c)] = beauty.planes[std::size_t(c)][i];
    if (settings.width > 0 && settings.width < beauty.width) {
        const int h = std::max(1, int(std::lround(double(beauty.height) * settings.width / beauty.width)));
        FloatImage small;
        if (const std::string failure = door.resize(linear, settings.width, h, "lanczos3", small); !failure.empty())
            refuse(path, failure);
        linear = std::move(small);
    }
    const int w = linear.width, h = linear.height;
    const std::vector<float>& px = linear.pixels;

    // Encode in place: px becomes the file's channels (nchannels of every 4 used).
    const int nchannels = format.alpha ? 4 : 3;
    std::vector<float> out(std::size_t(w) * std::size_t(h) * std::size_t(nchannels));
    const auto& bg = settings.background;
    for (std::size_t i = 0, n = std::size_t(w) * std::size_t(h); i < n; ++i) {
        const float* p = &px[4 * i];
        float* o = &out[std::size_t(nchannels) * i];
        if (format.encoding == Encoding::Display) {
            // Unpremultiply by the alpha as filtered (a downscale's Lanczos lobes can
            // take it outside [0, 1], as oiiotool --resize --unpremult does), store it clamped.
            const float a = p[3];
            for (int c = 0; c < 3; ++c) {
                float s = p[c];  // composite over the background (no alpha)
                if (format.alpha && a > 0) s = (p[c] - (1.0f - a) * bg[std::size_t(c)]) / a;
                o[c] = displayValue(s, settings.view);
            }
            if (format.alpha) o[3] = std::clamp(a, 0.0f, 1.0f);
        } else {
            for (int c = 0; c < nchannels; ++c) o[c] = p[c];
        }
    }

    oiio::WriteSpec spec;
    spec.width = w;
    spec.height = h;
    spec.type = oiio::PixelType::Float;
    if (format.encoding == Encoding::Display) spec.type = format.bits == 16 ? oiio::PixelType::UInt16 : oiio::PixelType::UInt8;
    if (format.encoding == Encoding::Layers) spec.type = oiio::PixelType::Half;
    spec.channels = nchannels == 4 ? std::vector<std::string>{"R", "G", "B", "A"}
                                   : std::vector<std::string>{"R", "G", "B"};
    spec.alphaChannel = nchannels == 4 ? 3 : -1;
    spec.strings.emplace_back("oiio:ColorSpace", format.encoding == Encoding::Display ? "sRGB" : "Linear");
    if (format.encoding == Encoding::Layers) spec.strings.emplace_back("compression", "zip");
    if (format.format == "jpeg") {
        // Quality 95 and full-resolution chroma: thin bright edges keep their color.
        spec.strings.emplace_back("Compression", "jpeg:95");
        spec.strings.emplace_back("jpeg:subsampling", "4:4:4");
    }
    // Straight alpha, as PNG and TIFF's "unassociated" alpha mean it.
    if (format.alpha && format.encoding == Encoding::Display) spec.ints.emplace_back("oiio:UnassociatedAlpha", 1);
    std::string description;
    for (const auto& [key, value] : settings.attributes) {
        spec.strings.emplace_back(key, value);
        if (value.find_first_of(" \t\n=") == std::string::npos && !value.empty())
            description += (description.empty() ? "" : " ") + key + "=" + value;
    }
    if (!description.empty()) spec.strings.emplace_back("ImageDescription", description);

    AtomicOutput file(path, OutputKind::Image);
    oiio::writeChecked(file, spec, out.data());
}

} // namespace hamilton::image
