/// \file frame_file.cpp
/// Frame files. EXR frames are written and read with OpenEXR directly, so that a
/// render, `--resume` and `hamilton farm status` never load OpenImageIO (its ~240
/// libraries' start-up cost, docs/DESIGN.md §1); other formats go through the module
/// (image/oiio_door.h). The EXR header is the one OpenImageIO 2.4 wrote for the
/// same frame (same channels and types, attributes, capDate for DateTime), so old
/// and new frames resume alike.

#include "image/frame_file.h"

#include "image/oiio_door.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/parallel.h"
#include "util/path.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>

#include <algorithm>
#include <cerrno>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>

namespace hamilton::image {

namespace {

/// Sizes OpenEXR's global thread pool, which compresses and decompresses blocks.
void setExrThreads(int threads)
{
    threads = std::max(1, threads);
    if (Imf::globalThreadCount() != threads) Imf::setGlobalThreadCount(threads);
}

bool isExrPath(const std::string& path) { return lowerExtension(path) == ".exr"; }

/// OpenEXR's compression for OpenImageIO's name[:level] ("zips:1"); the level
/// goes to the header (zip and zips: zlib level; dwaa and dwab: quality).
Imf::Compression compressionOf(const std::string& text, Imf::Header& header)
{
    const std::size_t colon = text.find(':');
    const std::string name = text.substr(0, colon);
    static const std::pair<const char*, Imf::Compression> kNames[] = {
        {"none", Imf::NO_COMPRESSION},     {"rle", Imf::RLE_COMPRESSION},   {"zips", Imf::ZIPS_COMPRESSION},
        {"zip", Imf::ZIP_COMPRESSION},     {"piz", Imf::PIZ_COMPRESSION},   {"pxr24", Imf::PXR24_COMPRESSION},
        {"b44", Imf::B44_COMPRESSION},     {"b44a", Imf::B44A_COMPRESSION}, {"dwaa", Imf::DWAA_COMPRESSION},
        {"dwab", Imf::DWAB_COMPRESSION}};
    for (const auto& [n, c] : kNames) {
        if (name != n) continue;
        if (colon != std::string::npos) {
            const std::string level = text.substr(colon + 1);
            char* end = nullptr;
            const double v = std::strtod(level.c_str(), &end);
            if (level.empty() || *end != '\0') throw ValueError("EXR compression '" + text + "': bad level");
            if (c == Imf::ZIP_COMPRESSION || c == Imf::ZIPS_COMPRESSION) header.zipCompressionLevel() = int(v);
            if (c == Imf::DWAA_COMPRESSION || c == Imf::DWAB_COMPRESSION) header.dwaCompressionLevel() = float(v);
        }
        return c;
    }
    throw ValueError("EXR compression '" + text + "' is not one of OpenEXR's (none, rle, zips, zip, piz, pxr24, "
                     "b44, b44a, dwaa, dwab)");
}

/// "YYYY:MM:DD HH:MM:SS", local time: the EXR capDate OpenImageIO writes as DateTime.
std::string captureDate()
{
    const std::time_t now = std::time(nullptr);
    std::tm local{};
    localtime_r(&now, &local);
    char buffer[32];
    std::strftime(buffer, sizeof buffer, "%Y:%m:%d %H:%M:%S", &local);
    return buffer;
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

/// True when the file's last bytes are `tail`.
bool endsWith(const std::string& path, const unsigned char* tail, std::size_t n)
{
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return false;
    unsigned char last[16] = {};
    const bool ok = n <= sizeof last && std::fseek(f, -long(n), SEEK_END) == 0 && std::fread(last, 1, n, f) == n;
    std::fclose(f);
    return ok && std::memcmp(last, tail, n) == 0;
}

/// A whole JPEG ends with the EOI marker.
bool endsWithJpegEoi(const std::string& path)
{
    static const unsigned char eoi[2] = {0xFF, 0xD9};
    return endsWith(path, eoi, sizeof eoi);
}

/// An EXR header attribute as text (string, int, float), or nothing.
std::optional<std::string> exrAttribute(const Imf::Header& header, const std::string& name)
{
    if (const auto* s = header.findTypedAttribute<Imf::StringAttribute>(name)) return s->value();
    if (const auto* i = header.findTypedAttribute<Imf::IntAttribute>(name)) return std::to_string(i->value());
    if (const auto* f = header.findTypedAttribute<Imf::FloatAttribute>(name)) {
        char buffer[32];
        std::snprintf(buffer, sizeof buffer, "%.9g", double(f->value()));
        return std::string(buffer);
    }
    return std::nullopt;
}

/// Every pixel of an open EXR decodes (into a scratch buffer of the file's own types).
bool exrPixelsRead(Imf::InputFile& in)
{
    const Imath::Box2i dw = in.header().dataWindow();
    const std::size_t width = std::size_t(dw.max.x - dw.min.x + 1);
    std::size_t pixelBytes = 0;
    for (auto c = in.header().channels().begin(); c != in.header().channels().end(); ++c)
        pixelBytes += c.channel().type == Imf::HALF ? 2 : 4;
    if (!in.isComplete() || pixelBytes == 0) return false;
    // A damaged header can claim any size (a flipped byte made a 64-pixel frame
    // 12,320,832 pixels wide, and its 8.7 GB band took minutes to zero). Hamilton
    // writes no frame with rows over 64 MiB (1.5 million pixels of every layer)
    // or over 2^32 pixels: a header beyond either is not one of its frames.
    const std::size_t height = std::size_t(std::int64_t(dw.max.y) - dw.min.y + 1);
    if (dw.max.x < dw.min.x || dw.max.y < dw.min.y || width * pixelBytes > (std::size_t(64) << 20) ||
        width * height > (std::size_t(1) << 32))
        return false;
    // Decode in bands of rows so a large frame does not need a second frame of memory;
    // the band is not zeroed first (OpenEXR writes every byte of it).
    const int band = int(std::min(height, std::max<std::size_t>(16, (std::size_t(16) << 20) / (width * pixelBytes))));
    const std::unique_ptr<char[]> buffer(new char[width * pixelBytes * std::size_t(band)]);
    for (int y0 = dw.min.y; y0 <= dw.max.y; y0 += band) {  // band ≥ 1: height ≥ 1
        const int y1 = std::min(dw.max.y, y0 + band - 1);
        Imf::FrameBuffer fb;
        std::size_t offset = 0;
        // Base pointers are for pixel (0, 0) of the data window's coordinates.
        char* origin = buffer.get() - std::ptrdiff_t(dw.min.x) * std::ptrdiff_t(pixelBytes) -
                       std::ptrdiff_t(y0) * std::ptrdiff_t(width * pixelBytes);
        for (auto c = in.header().channels().begin(); c != in.header().channels().end(); ++c) {
            fb.insert(c.name(), Imf::Slice(c.channel().type, origin + offset, pixelBytes, width * pixelBytes));
            offset += c.channel().type == Imf::HALF ? 2 : 4;
        }
        in.setFrameBuffer(fb);
        in.readPixels(y0, y1);
    }
    return true;
}

/// Walks the attributes of the single-part EXR header at the start of `f` (a file of
/// `fileSize` bytes) without allocating: visit(name, type, valueOffset, valueBytes)
/// for each attribute whose value ends within the file. True when the header's end
/// was reached that way.
template <typename Visit>
bool walkExrHeader(std::FILE* f, std::uint64_t fileSize, Visit visit)
{
    unsigned char start[8];
    if (std::fread(start, 1, 8, f) != 8 || start[0] != 0x76 || start[1] != 0x2f || start[2] != 0x31 ||
        start[3] != 0x01 || (start[5] & 0x10)) // magic; version flags: not multi-part
        return false;
    std::uint64_t at = 8;
    char name[256], type[256];
    const auto readName = [&](char* out) {
        // A name or type: at most 255 characters and a terminating NUL.
        for (int n = 0; n < 256; ++n) {
            const int c = std::fgetc(f);
            if (c == EOF) return false;
            ++at;
            out[n] = char(c);
            if (c == 0) return true;
        }
        return false;
    };
    for (int attributes = 0; attributes < 100000; ++attributes) {
        if (!readName(name)) return false;
        if (!name[0]) return true; // the header's end
        unsigned char size[4];
        if (!readName(type) || std::fread(size, 1, 4, f) != 4) return false;
        at += 4;
        const std::uint32_t bytes = std::uint32_t(size[0]) | std::uint32_t(size[1]) << 8 |
                                    std::uint32_t(size[2]) << 16 | std::uint32_t(size[3]) << 24;
        if (bytes > 0x7fffffffu || at + bytes > fileSize) return false;
        visit(name, type, at, bytes);
        at += bytes;
        if (std::fseek(f, long(at), SEEK_SET) != 0) return false;
    }
    return false;
}

/// True when the EXR file's header fits in the file: a single-part header whose
/// every attribute (name, type, 4-byte size, value) ends within the file, walked
/// without allocating. OpenEXR sizes a string attribute's buffer from its size field
/// before it reads it: a 3 KB file claiming a 2 GB string made it allocate and zero
/// 2 GB (found by exr_header_fuzz). Our frames are single-part scanline files.
bool exrHeaderFits(const std::string& path)
{
    std::error_code ec;
    const auto fileSize = std::filesystem::file_size(path, ec);
    if (ec) return false;
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return false;
    const bool fits = walkExrHeader(f, fileSize, [](const char*, const char*, std::uint64_t, std::uint32_t) {});
    std::fclose(f);
    return fits;
}

FrameStamp readExrStamp(const std::string& path, bool readPixels)
{
    FrameStamp stamp;
    if (!exrHeaderFits(path)) return stamp; // not an EXR, or its header claims more than the file holds
    try {
        setExrThreads(threadCount());
        Imf::InputFile in(path.c_str());
        const Imf::Header& header = in.header();
        const Imath::Box2i dw = header.dataWindow();
        stamp.width = dw.max.x - dw.min.x + 1;
        stamp.height = dw.max.y - dw.min.y + 1;
        stamp.frame = parseInt(exrAttribute(header, "hamilton:frame").value_or(""));
        stamp.sceneHash = exrAttribute(header, "hamilton:scene_hash").value_or("");
        stamp.renderMode = exrAttribute(header, "hamilton:render_mode").value_or("");
        stamp.preview = exrAttribute(header, "hamilton:preview").value_or("");
        stamp.readable = !readPixels || exrPixelsRead(in);
    } catch (const std::exception&) {
        stamp.readable = false;  // not an EXR, cut short, corrupt: the frame is not there
    }
    return stamp;
}


} // namespace

struct LayerStream::Impl {
    int width = 0, height = 0;
    std::vector<LayerChannel> channels;
    std::vector<char> isPlane;  ///< per channel: written from a float plane of its own
    std::size_t pixelBytes = 0; ///< of the interleaved channels
    std::vector<std::pair<std::string, int>> late;
    AtomicOutput out;
    std::unique_ptr<Imf::OutputFile> file;
    int nextRow = 0;

    explicit Impl(const std::string& path) : out(path, OutputKind::Image) {}
};

LayerStream::LayerStream(const std::string& path, const LayeredImage& image,
                         std::vector<std::pair<std::string, int>> late)
{
    if (image.width <= 0 || image.height <= 0 || image.channels.empty() ||
        (!image.planes.empty() && image.planes.size() != image.channels.size()))
        throw ValueError("writeLayers: empty image for " + path);
    Imf::Header header(image.width, image.height);
    header.compression() = compressionOf(image.compression, header);
    std::size_t pixelBytes = 0;
    std::vector<char> isPlane;
    for (std::size_t i = 0; i < image.channels.size(); ++i) {
        const LayerChannel& c = image.channels[i];
        header.channels().insert(c.name, Imf::Channel(c.half ? Imf::HALF : Imf::FLOAT));
        const bool plane = !image.planes.empty() && image.planes[i];
        if (plane && c.half) throw ValueError("writeLayers: half channel " + c.name + " given as a float plane");
        if (!plane) pixelBytes += c.half ? 2 : 4;
        isPlane.push_back(plane);
    }
    Imf::addCapDate(header, captureDate());
    for (const auto& [key, value] : image.ints) header.insert(key, Imf::IntAttribute(value));
    for (const auto& [key, value] : image.strings) header.insert(key, Imf::StringAttribute(value));
    for (const auto& [key, width] : late) {
        if (width < 0) throw ValueError("writeLayers: late attribute " + key + " of width " + std::to_string(width));
        if (width == kLateFloat) header.insert(key, Imf::FloatAttribute(0.0f));
        else header.insert(key, Imf::StringAttribute(std::string(std::size_t(width), ' ')));
    }
    setExrThreads(image.threads);
    mImpl = std::make_unique<Impl>(path);
    mImpl->width = image.width;
    mImpl->height = image.height;
    mImpl->channels = image.channels;
    mImpl->isPlane = std::move(isPlane);
    mImpl->pixelBytes = pixelBytes;
    mImpl->late = std::move(late);
    try {
        mImpl->file = std::make_unique<Imf::OutputFile>(mImpl->out.temporaryPath().c_str(), header);
    } catch (const std::exception& e) {
        mImpl->out.fail(e.what());
    }
}

LayerStream::~LayerStream() = default; // unfinished: the temporary goes (AtomicOutput)

void LayerStream::writeRows(const LayeredImage& band, int y0)
{
    const Impl& layout = *mImpl;
    const std::string& path = mImpl->out.path();
    if (band.width != layout.width || band.height < 1 || y0 != mImpl->nextRow || y0 + band.height > layout.height ||
        (!band.planes.empty() && band.planes.size() != layout.channels.size()))
        throw ValueError("writeLayers: rows " + std::to_string(y0) + "+" + std::to_string(band.height) +
                         " do not continue " + path + " at row " + std::to_string(mImpl->nextRow));
    if (mImpl->pixelBytes > 0 && !band.pixels) throw ValueError("writeLayers: no pixels for " + path);
    // The caller's buffers, one slice per channel, for rows [y0, y0 + height).
    Imf::FrameBuffer fb;
    const std::size_t pixelBytes = mImpl->pixelBytes;
    const Imath::V2i origin(0, y0);
    std::size_t offset = 0;
    for (std::size_t i = 0; i < layout.channels.size(); ++i) {
        const LayerChannel& c = layout.channels[i];
        const bool plane = layout.isPlane[i];
        if (plane != (!band.planes.empty() && band.planes[i]))
            throw ValueError("writeLayers: channel " + c.name + " changed its layout in " + path);
        if (plane) {
            fb.insert(c.name, Imf::Slice::Make(Imf::FLOAT, band.planes[i], origin, band.width, band.height,
                                               sizeof(float), sizeof(float) * std::size_t(band.width)));
            continue;
        }
        fb.insert(c.name, Imf::Slice::Make(c.half ? Imf::HALF : Imf::FLOAT, band.pixels + offset, origin, band.width,
                                           band.height, pixelBytes, pixelBytes * std::size_t(band.width)));
        offset += c.half ? 2 : 4;
    }
    try {
        mImpl->file->setFrameBuffer(fb);
        mImpl->file->writePixels(band.height); // converted and compressed on OpenEXR's pool
    } catch (const std::exception& e) {
        mImpl->out.fail(e.what());
    }
    mImpl->nextRow += band.height;
}

void LayerStream::finish(const std::vector<std::pair<std::string, std::string>>& lateValues)
{
    const std::string& path = mImpl->out.path();
    if (mImpl->nextRow != mImpl->height)
        throw ValueError("writeLayers: " + path + " finished at row " + std::to_string(mImpl->nextRow) + " of " +
                         std::to_string(mImpl->height));
    // The late values as the bytes they take in the header: a string right-aligned
    // in its spaces, a float as OpenEXR stores it (IEEE 754 single, little-endian).
    std::vector<std::string> lateBytes;
    for (const auto& [key, width] : mImpl->late) {
        std::string value;
        for (const auto& [k, v] : lateValues)
            if (k == key) value = v;
        if (width != kLateFloat) {
            if (value.size() > std::size_t(width)) value.resize(std::size_t(width));
            lateBytes.push_back(std::string(std::size_t(width) - value.size(), ' ') + value);
            continue;
        }
        char* end = nullptr;
        const float number = value.empty() ? 0.0f : std::strtof(value.c_str(), &end);
        if (!value.empty() && (end == value.c_str() || *end != '\0'))
            throw ValueError("writeLayers: late attribute " + key + " of " + path + " is a float, got '" + value + "'");
        std::uint32_t bits = 0;
        std::memcpy(&bits, &number, sizeof bits);
        lateBytes.push_back({char(bits & 0xff), char(bits >> 8 & 0xff), char(bits >> 16 & 0xff), char(bits >> 24)});
    }
    mImpl->file.reset(); // writes the line offsets and closes
    if (!mImpl->late.empty()) {
        // The late values, over the placeholders the header holds.
        const std::string& temporary = mImpl->out.temporaryPath();
        std::error_code ec;
        const auto fileSize = std::filesystem::file_size(temporary, ec);
        std::FILE* f = ec ? nullptr : std::fopen(temporary.c_str(), "r+b");
        if (!f) mImpl->out.fail(std::strerror(errno));
        std::vector<std::pair<std::uint64_t, std::string>> patches;
        walkExrHeader(f, fileSize, [&](const char* name, const char* type, std::uint64_t at, std::uint32_t bytes) {
            for (std::size_t i = 0; i < mImpl->late.size(); ++i) {
                const auto& [key, width] = mImpl->late[i];
                if (key != name || std::strcmp(type, width == kLateFloat ? "float" : "string") != 0 ||
                    bytes != lateBytes[i].size())
                    continue;
                patches.emplace_back(at, lateBytes[i]);
            }
        });
        bool ok = patches.size() == mImpl->late.size();
        for (const auto& [at, text] : patches)
            ok = ok && std::fseek(f, long(at), SEEK_SET) == 0 && std::fwrite(text.data(), 1, text.size(), f) == text.size();
        ok = std::fclose(f) == 0 && ok;
        if (!ok) mImpl->out.fail("could not fill in the header's late attributes");
    }
    mImpl->out.commit();
}

void writeLayers(const std::string& path, const LayeredImage& image)
{
    LayerStream stream(path, image);
    stream.writeRows(image, 0);
    stream.finish();
}

FrameStamp readFrameStamp(const std::string& path, bool readPixels)
{
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) return {};
    if (isExrPath(path)) return readExrStamp(path, readPixels);
    FrameStamp stamp;
    oiio::Header spec;
    FloatImage pixels;
    // A cut-short PNG is refused after its header, before its pixels
    // (readPixelsWithin: image/png_structure.h).
    const std::string failure =
        readPixels ? oiio::readPixelsWithin(path, pixels, spec) : oiio::door().readHeader(path, spec);
    stamp.width = spec.width;
    stamp.height = spec.height;
    const std::string* described = spec.attribute("ImageDescription");
    const auto text = [&](const std::string& key) {
        const std::string* v = spec.attribute(key);
        return v && !v->empty() ? *v : described ? describedValue(*described, key) : "";
    };
    stamp.frame = parseInt(text("hamilton:frame"));
    stamp.sceneHash = text("hamilton:scene_hash");
    stamp.renderMode = text("hamilton:render_mode");
    const std::string* preview = spec.attribute("hamilton:preview");
    stamp.preview = preview ? *preview : "";
    // The pixels must read back: a truncated file has a valid header. libjpeg fills
    // a cut-short JPEG with grey and reports no error: a whole JPEG ends with EOI.
    stamp.readable = failure.empty() &&
                     (spec.format != "jpeg" || !readPixels || endsWithJpegEoi(path));
    return stamp;
}

std::optional<std::string> readHeaderAttribute(const std::string& path, const std::string& name)
{
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
    if (isExrPath(path)) {
        if (!exrHeaderFits(path)) return std::nullopt;
        try {
            Imf::InputFile in(path.c_str());
            return exrAttribute(in.header(), name);
        } catch (const std::exception&) {
            return std::nullopt;
        }
    }
    oiio::Header spec;
    if (!oiio::door().readHeader(path, spec).empty()) return std::nullopt;
    const std::string* value = spec.attribute(name);
    return value ? std::optional<std::string>(*value) : std::nullopt;
}

} // namespace hamilton::image
