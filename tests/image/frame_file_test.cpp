// Tests of EXR frame files written and read with OpenEXR directly
// (image/frame_file.h): the pixels read back bitwise by OpenImageIO (an
// independent reader, through readImage), in the channels' own types; the header
// attributes the frame's stamp is made of; a file cut short or not an EXR is not
// a frame; and none of this opens the OpenImageIO module (image/oiio_door.h).

#include "image/frame_file.h"
#include "image/image_io.h"
#include "image/oiio_door.h"
#include "util/error.h"
#include "util/memory.h"

#include <gtest/gtest.h>

#include <Imath/half.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <unistd.h>

using namespace hamilton;
using namespace hamilton::image;

namespace {

namespace fs = std::filesystem;

constexpr int kW = 37, kH = 23;  // odd sizes: no row or block boundary is special

struct Frame {
    std::vector<LayerChannel> channels = {{"R", true}, {"A", true}, {"Z", false}, {"N.X", false}};
    std::vector<unsigned char> bytes;
    std::size_t pixelBytes = 2 + 2 + 4 + 4;

    /// Channel c of pixel i as float (what it holds in its own type).
    float value(int i, int c) const
    {
        if (c < 2) return float(Imath::half(0.001f * float(i) + 0.25f * float(c)));
        return c == 2 ? 1e-3f * float(i * i) + 0.123456789f : -float(i) / 7.0f;
    }

    Frame()
    {
        bytes.resize(pixelBytes * kW * kH);
        for (int i = 0; i < kW * kH; ++i) {
            unsigned char* p = bytes.data() + pixelBytes * std::size_t(i);
            for (int c = 0; c < 2; ++c) {
                const Imath::half h(value(i, c));
                std::memcpy(p + 2 * c, &h, 2);
            }
            const float z = value(i, 2), n = value(i, 3);
            std::memcpy(p + 4, &z, 4);
            std::memcpy(p + 8, &n, 4);
        }
    }

    LayeredImage image(const std::string& compression) const
    {
        LayeredImage l;
        l.width = kW;
        l.height = kH;
        l.channels = channels;
        l.alphaChannel = 1;
        l.depthChannel = 2;
        l.pixels = bytes.data();
        l.compression = compression;
        l.threads = 2;
        l.ints = {{"hamilton:frame", 42}};
        l.strings = {{"hamilton:scene_hash", "0123456789abcdef"}, {"hamilton:render_mode", "volume"},
                     {"hamilton:render_seconds", "1.250"}};
        return l;
    }
};

std::string tempPath(const std::string& name)
{
    const fs::path dir = fs::temp_directory_path() / ("hamilton_frame_file_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    return (dir / name).string();
}

std::string fileBytes(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

void writeBytes(const std::string& path, const std::string& bytes)
{
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

/// Where the size field of the header attribute `name` of type `type` lies in an
/// EXR file's bytes (its value follows it), or npos.
std::size_t attributeSizeAt(const std::string& bytes, const std::string& name, const std::string& type)
{
    const std::string key = name + '\0' + type + '\0';
    const std::size_t at = bytes.find(key);
    return at == std::string::npos ? at : at + key.size();
}

} // namespace

TEST(FrameFile, ExrStampReadsBackWithoutOpeningOpenImageIO)
{
    const Frame frame;
    const std::string path = tempPath("stamp.exr");
    writeLayers(path, frame.image("zips:1"));
    const FrameStamp stamp = readFrameStamp(path);
    EXPECT_TRUE(stamp.readable);
    EXPECT_EQ(stamp.width, kW);
    EXPECT_EQ(stamp.height, kH);
    ASSERT_TRUE(stamp.frame.has_value());
    EXPECT_EQ(*stamp.frame, 42);
    EXPECT_EQ(stamp.sceneHash, "0123456789abcdef");
    EXPECT_EQ(stamp.renderMode, "volume");
    EXPECT_EQ(stamp.preview, "");
    EXPECT_EQ(readHeaderAttribute(path, "hamilton:render_seconds").value_or("missing"), "1.250");
    EXPECT_EQ(readHeaderAttribute(path, "hamilton:frame").value_or("missing"), "42");
    EXPECT_FALSE(readHeaderAttribute(path, "hamilton:nothing").has_value());
    // Everything above is OpenEXR alone: a render to EXR never pays for OpenImageIO.
    EXPECT_FALSE(oiio::doorOpened());
}

TEST(FrameFile, ExrPixelsReadBackBitwiseThroughOpenImageIO)
{
    const Frame frame;
    for (const std::string compression : {"zips:1", "zip", "none", "rle", "piz"}) {
        SCOPED_TRACE(compression);
        const std::string path = tempPath("pixels-" + compression.substr(0, 4) + ".exr");
        writeLayers(path, frame.image(compression));
        const FloatImage back = readImage(path);  // OpenImageIO: an independent reader
        ASSERT_EQ(back.width, kW);
        ASSERT_EQ(back.height, kH);
        // OIIO orders R, A, Z first and the rest as the file lists them.
        ASSERT_EQ(back.channels, (std::vector<std::string>{"R", "A", "Z", "N.X"}));
        int wrong = 0;
        for (int i = 0; i < kW * kH; ++i)
            for (int c = 0; c < 4; ++c) {
                const float v = back.pixels[std::size_t(i) * 4 + std::size_t(c)], w = frame.value(i, c);
                wrong += std::memcmp(&v, &w, 4) != 0;
            }
        EXPECT_EQ(wrong, 0);
    }
}

TEST(FrameFile, ALateFloatIsANumberOpenImageIOReads)
{
    // A late float (hamilton:render_seconds) is an EXR float attribute, filled in at
    // finish(): OpenImageIO reads it as a float (its text is the float's "%.9g", not
    // the string written), next to a late string right-aligned in its spaces.
    const Frame frame;
    const std::string path = tempPath("late.exr");
    LayeredImage image = frame.image("zips:1");
    image.strings.clear();
    {
        LayerStream stream(path, image, {{"hamilton:render_seconds", kLateFloat}, {"hamilton:note", 6}});
        stream.writeRows(image, 0);
        stream.finish({{"hamilton:render_seconds", "0.798"}, {"hamilton:note", "ok"}});
    }
    const std::string bytes = fileBytes(path);
    EXPECT_NE(attributeSizeAt(bytes, "hamilton:render_seconds", "float"), std::string::npos);
    EXPECT_EQ(attributeSizeAt(bytes, "hamilton:render_seconds", "string"), std::string::npos);
    char expected[32];
    std::snprintf(expected, sizeof expected, "%.9g", double(0.798f));
    oiio::Header spec;
    ASSERT_EQ(oiio::door().readHeader(path, spec), "");
    ASSERT_NE(spec.attribute("hamilton:render_seconds"), nullptr);
    EXPECT_EQ(*spec.attribute("hamilton:render_seconds"), expected);
    ASSERT_NE(spec.attribute("hamilton:note"), nullptr);
    EXPECT_EQ(*spec.attribute("hamilton:note"), "    ok");
    EXPECT_EQ(readHeaderAttribute(path, "hamilton:render_seconds").value_or("missing"), expected);

    // Not a number: refused, and nothing is left.
    const std::string bad = tempPath("late-bad.exr");
    {
        LayerStream stream(bad, image, {{"hamilton:render_seconds", kLateFloat}});
        stream.writeRows(image, 0);
        EXPECT_THROW(stream.finish({{"hamilton:render_seconds", "soon"}}), ValueError);
    }
    EXPECT_FALSE(fs::exists(bad));
}

TEST(FrameFile, ACutShortOrForeignFileIsNoFrame)
{
    const Frame frame;
    const std::string path = tempPath("whole.exr");
    writeLayers(path, frame.image("zips:1"));
    const auto size = fs::file_size(path);
    for (const auto keep : {size - 1, size / 2, std::uintmax_t(40)}) {
        SCOPED_TRACE(keep);
        const std::string cut = tempPath("cut.exr");
        fs::copy_file(path, cut, fs::copy_options::overwrite_existing);
        fs::resize_file(cut, keep);
        EXPECT_FALSE(readFrameStamp(cut).readable);
    }
    const std::string text = tempPath("text.exr");
    std::ofstream(text) << "not an EXR\n";
    EXPECT_FALSE(readFrameStamp(text).readable);
    EXPECT_FALSE(readFrameStamp(tempPath("missing.exr")).readable);
    EXPECT_FALSE(readHeaderAttribute(text, "hamilton:frame").has_value());
}

TEST(FrameFile, UnknownCompressionIsRefusedAndNothingIsLeft)
{
    const Frame frame;
    const std::string path = tempPath("refused.exr");
    EXPECT_THROW(writeLayers(path, frame.image("lzma")), ValueError);
    EXPECT_FALSE(fs::exists(path));
}

TEST(FrameFile, FloatPlanesWriteWhatTheInterleavedBufferWrites)
{
    // Z and N.X from planes of their own, R and A interleaved as halves.
    const Frame frame;
    std::vector<float> z(std::size_t(kW) * kH), n(z.size());
    std::vector<unsigned char> halves(4 * z.size());
    for (int i = 0; i < kW * kH; ++i) {
        z[std::size_t(i)] = frame.value(i, 2);
        n[std::size_t(i)] = frame.value(i, 3);
        std::memcpy(&halves[4 * std::size_t(i)], frame.bytes.data() + frame.pixelBytes * std::size_t(i), 4);
    }
    const std::string a = tempPath("interleaved.exr"), b = tempPath("planar.exr");
    writeLayers(a, frame.image("zips:1"));
    LayeredImage planar = frame.image("zips:1");
    planar.pixels = halves.data();
    planar.planes = {nullptr, nullptr, z.data(), n.data()};
    writeLayers(b, planar);
    const FloatImage x = readImage(a), y = readImage(b);
    ASSERT_EQ(x.pixels.size(), y.pixels.size());
    EXPECT_EQ(std::memcmp(x.pixels.data(), y.pixels.data(), x.pixels.size() * sizeof(float)), 0);
    // A half channel cannot come from a float plane: OpenEXR does not convert on output.
    planar.planes = {z.data(), nullptr, nullptr, n.data()};
    EXPECT_THROW(writeLayers(tempPath("refused.exr"), planar), ValueError);
}

TEST(FrameFile, AHeaderAttributeLargerThanTheFileIsNoFrame)
{
    // A string attribute whose size field claims 2 GB in a small file (found by
    // exr_header_fuzz): OpenEXR would size its buffer from it, allocating and zeroing
    // 2 GB, before finding the file too short. The bounded header walk refuses it
    // first, for --resume (readFrameStamp) and farm status (readHeaderAttribute).
    const Frame frame;
    const std::string path = tempPath("claims.exr");
    writeLayers(path, frame.image("rle"));
    std::string bytes = fileBytes(path);
    ASSERT_TRUE(readFrameStamp(path).readable);
    const std::size_t size = attributeSizeAt(bytes, "hamilton:scene_hash", "string");
    ASSERT_NE(size, std::string::npos);
    const std::int32_t claimed = 0x7ffffff0;
    std::memcpy(&bytes[size], &claimed, 4);
    writeBytes(path, bytes);
    EXPECT_FALSE(readFrameStamp(path).readable);
    EXPECT_FALSE(readFrameStamp(path, false).readable);
    EXPECT_FALSE(readHeaderAttribute(path, "hamilton:frame").has_value());
    // The same file with the size restored reads again (the walk refuses only what
    // does not fit).
    const std::int32_t real = 16;
    std::memcpy(&bytes[size], &real, 4);
    writeBytes(path, bytes);
    EXPECT_TRUE(readFrameStamp(path).readable);
}

TEST(FrameFile, AHeaderClaimingAHugeFrameIsNoFrame)
{
    // One flipped byte of a 37-pixel-wide frame's dataWindow (found by mutating
    // frames): it claims rows of 12 million pixels. Not one of our frames; it must
    // be refused without decoding (which once allocated and zeroed 8.7 GB).
    const Frame frame;
    const std::string path = tempPath("huge.exr");
    writeLayers(path, frame.image("rle"));
    std::string bytes = fileBytes(path);
    const std::size_t size = attributeSizeAt(bytes, "dataWindow", "box2i");
    ASSERT_NE(size, std::string::npos);
    const std::size_t xMax = size + 4 + 8;  // size, then xMin, yMin, xMax, yMax
    std::int32_t claimed = 0;
    std::memcpy(&claimed, &bytes[xMax], 4);
    ASSERT_EQ(claimed, kW - 1);
    claimed = 12320831;
    std::memcpy(&bytes[xMax], &claimed, 4);
    writeBytes(path, bytes);
    const FrameStamp stamp = readFrameStamp(path);
    EXPECT_EQ(stamp.width, 12320832);  // the header still reads: that is what it claims
    EXPECT_FALSE(stamp.readable);
}

/// The CRC-32 of PNG chunks (ISO 3309), bit by bit.
std::uint32_t pngCrc(const std::string& bytes)
{
    std::uint32_t c = 0xffffffffu;
    for (const unsigned char byte : bytes) {
        c ^= byte;
        for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return c ^ 0xffffffffu;
}

std::string bigEndian(std::uint32_t v)
{
    return {char(v >> 24), char((v >> 16) & 0xff), char((v >> 8) & 0xff), char(v & 0xff)};
}

/// A PNG chunk: length, type, data, CRC of type and data.
std::string pngChunk(const std::string& type, const std::string& data)
{
    return bigEndian(std::uint32_t(data.size())) + type + data + bigEndian(pngCrc(type + data));
}

TEST(FrameFile, ASmallFileDeclaringAHugeImageIsRefusedBeforeItsPixels)
{
    // Issue 28: a 65-byte PNG whose header declares 200000 × 200000 RGBA pixels (no
    // pixel data): 640 GB as float, above half the memory of any machine this runs on
    // (asserted). readImage (diff, reports), displayFrame (sheets, movies) and the
    // frame stamps (resume, farm status) refuse it from the header, naming the size
    // and the limit, instead of allocating it.
    const std::string path = tempPath("declared.png");
    std::string ihdr = bigEndian(200000) + bigEndian(200000);
    ihdr += std::string{char(8), char(6), char(0), char(0), char(0)}; // 8 bits, RGBA
    const std::string emptyZlib("\x78\x9c\x03\x00\x00\x00\x00\x01", 8); // a zlib stream of nothing
    writeBytes(path, std::string("\x89PNG\r\n\x1a\n", 8) + pngChunk("IHDR", ihdr) + pngChunk("IDAT", emptyZlib) +
                         pngChunk("IEND", ""));
    const double declared = 200000.0 * 200000.0 * 4 * sizeof(float);
    ASSERT_GT(declared, double(defaultMemoryLimitBytes()));
    try {
        (void)readImage(path);
        ADD_FAILURE() << "a header declaring 200000 x 200000 pixels was read";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("it declares 200000x200000 pixels of 4 channels"), std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("half the physical memory"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(readFrameStamp(path).readable);
}
