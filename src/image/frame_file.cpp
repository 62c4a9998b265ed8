#include "image/frame_file.h"

#include "util/atomic_file.h"
#include "util/error.h"

#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>

namespace hamilton::image {

namespace {

/// Sizes OpenEXR's compression pool (OIIO applies "exr_threads" when an EXR
/// ImageOutput is created).
void setExrThreads(int threads)
{
    int current = 0;
    if (!OIIO::getattribute("exr_threads", current) || current != threads) OIIO::attribute("exr_threads", threads);
}

/// The value of `key` among the `key=value` words of `text`, or "".
std::string describedValue(const std::string& text, const std::string& key)
{
    std::istringstream words(text);
    std::string word;
    while (words >> word)
        if (word.size() > key.size() && word.compare(0, key.size(), key) == 0 && word[key.size()] == '=')
            return word.substr(key.size() + 1);
    return "";
}

std::optional<int> parseInt(const std::string& text)
{
    if (text.empty()) return std::nullopt;
    char* end = nullptr;
    const long v = std::strtol(text.c_str(), &end, 10);
    if (!end || *end != '\0') return std::nullopt;
    return int(v);
}

bool endsWithJpegEoi(const std::string& path)
{
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return false;
    unsigned char tail[2] = {0, 0};
    const bool ok = std::fseek(f, -2, SEEK_END) == 0 && std::fread(tail, 1, 2, f) == 2;
    std::fclose(f);
    return ok && tail[0] == 0xFF && tail[1] == 0xD9;
}

} // namespace

void writeLayers(const std::string& path, const LayeredImage& image)
{
    if (image.width <= 0 || image.height <= 0 || image.channels.empty() || !image.pixels)
        throw ValueError("writeLayers: empty image for " + path);
    OIIO::ImageSpec spec(image.width, image.height, int(image.channels.size()), OIIO::TypeDesc::FLOAT);
    spec.channelnames.clear();
    spec.channelformats.clear();
    for (const LayerChannel& c : image.channels) {
        spec.channelnames.push_back(c.name);
        spec.channelformats.push_back(c.half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
    }
    spec.alpha_channel = image.alphaChannel;
    spec.z_channel = image.depthChannel;
    spec.attribute("compression", image.compression);
    spec.attribute("oiio:ColorSpace", "Linear");
    for (const auto& [key, value] : image.ints) spec.attribute(key, value);
    for (const auto& [key, value] : image.strings) spec.attribute(key, value);

    setExrThreads(image.threads);
    AtomicOutput out(path);
    std::unique_ptr<OIIO::ImageOutput> writer = OIIO::ImageOutput::create(out.temporaryPath());
    if (!writer) out.fail(OIIO::geterror());
    if (!writer->open(out.temporaryPath(), spec)) out.fail(writer->geterror());
    // Native data (TypeDesc::UNKNOWN): no conversion; all scanlines in one call.
    if (!writer->write_scanlines(0, image.height, 0, OIIO::TypeDesc::UNKNOWN, image.pixels))
        out.fail(writer->geterror());
    if (!writer->close()) out.fail(writer->geterror());
    writer.reset();
    out.commit();
}

FrameStamp readFrameStamp(const std::string& path, bool readPixels)
{
    FrameStamp stamp;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) return stamp;
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path);
    if (!in) {
        (void)OIIO::geterror();
        return stamp;
    }
    const OIIO::ImageSpec spec = in->spec();
    stamp.width = spec.width;
    stamp.height = spec.height;
    const std::string description = spec.get_string_attribute("ImageDescription");
    const auto text = [&](const std::string& key) {
        const std::string v = spec.get_string_attribute(key);
        return v.empty() ? describedValue(description, key) : v;
    };
    if (const OIIO::ParamValue* f = spec.find_attribute("hamilton:frame", OIIO::TypeDesc::INT))
        stamp.frame = f->get_int();
    else
        stamp.frame = parseInt(text("hamilton:frame"));
    stamp.sceneHash = text("hamilton:scene_hash");
    stamp.renderMode = text("hamilton:render_mode");
    stamp.preview = spec.get_string_attribute("hamilton:preview");
    stamp.readable = true;
    if (readPixels) {
        // The pixels must read back: a truncated file has a valid header.
        std::vector<float> pixels(std::size_t(spec.width) * std::size_t(spec.height) * std::size_t(spec.nchannels));
        stamp.readable = in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data());
        if (!stamp.readable) (void)in->geterror();
        // libjpeg fills a cut-short JPEG with grey and OIIO reports no error: a
        // whole JPEG ends with the EOI marker FF D9.
        if (stamp.readable && std::string(in->format_name()) == "jpeg") stamp.readable = endsWithJpegEoi(path);
    }
    in->close();
    return stamp;
}

std::optional<std::string> readHeaderAttribute(const std::string& path, const std::string& name)
{
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path);
    if (!in) {
        (void)OIIO::geterror();
        return std::nullopt;
    }
    const OIIO::ParamValue* p = in->spec().find_attribute(name);
    std::optional<std::string> value;
    if (p && p->type() == OIIO::TypeDesc::STRING) value = p->get_string();
    else if (p && p->type() == OIIO::TypeDesc::FLOAT) {
        char buffer[32];
        std::snprintf(buffer, sizeof buffer, "%.9g", double(p->get_float()));
        value = buffer;
    } else if (p && p->type() == OIIO::TypeDesc::INT) value = std::to_string(p->get_int());
    in->close();
    return value;
}

} // namespace hamilton::image
