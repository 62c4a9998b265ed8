// output.layers and output.compression in the EXR (render/exr_output.cpp), read back
// with OpenImageIO (an independent reader): a subset of layers gives exactly its
// channels, at the same types, with pixels bitwise equal to the every-layer file's;
// each lossless compression round-trips every channel bitwise.

#include "fractal/volume.h"
#include "render/exr_output.h"
#include "render/renderer.h"
#include "sphere_volume.h"

#include <Imath/half.h>
#include <OpenImageIO/imageio.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>

namespace hamilton::render {
namespace {

/// A file's channels: name → (type, every pixel as float; halves convert exactly).
struct Channels {
    std::vector<std::string> names;
    std::map<std::string, OIIO::TypeDesc> types;
    std::map<std::string, std::vector<float>> values;
    std::string compression;
};

Channels readChannels(const std::string& path)
{
    Channels out;
    auto in = OIIO::ImageInput::open(path);
    EXPECT_TRUE(in) << OIIO::geterror();
    if (!in) return out;
    const OIIO::ImageSpec& spec = in->spec();
    std::vector<float> pixels(std::size_t(spec.width) * spec.height * spec.nchannels);
    EXPECT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data()));
    out.compression = spec.get_string_attribute("compression");
    for (int c = 0; c < spec.nchannels; ++c) {
        const std::string& name = spec.channelnames[c];
        out.names.push_back(name);
        out.types[name] = spec.channelformat(c);
        std::vector<float>& v = out.values[name];
        for (std::size_t i = 0; i < std::size_t(spec.width) * spec.height; ++i)
            v.push_back(pixels[i * std::size_t(spec.nchannels) + std::size_t(c)]);
    }
    return out;
}

bool bitwiseEqual(const std::vector<float>& a, const std::vector<float>& b)
{
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

std::string outputDir()
{
    const std::string dir = std::string(HAMILTON_BINARY_DIR) + "/tests/exr_layers_out";
    std::filesystem::create_directories(dir);
    return dir;
}

/// A 40×30 frame of a unit sphere: every channel varies (hits and background).
const Framebuffer& frame()
{
    static const Framebuffer fb = [] {
        const fractal::Volume vol = testing::sphereVolume(1.0, {0, 0, 0}, 0.02);
        FrameParams p;
        p.camera.position = {0.3, 0.2, -3.0};
        p.camera.lookAt = {0, 0, 0};
        p.render.width = 40;
        p.render.height = 30;
        p.volume.voxelSize = 0.02;
        return renderFrame(p, &vol);
    }();
    return fb;
}

unsigned bit(ExrLayer l) { return 1u << int(l); }

} // namespace

TEST(ExrLayers, SubsetHasExactlyItsChannelsAndTheSamePixels)
{
    const std::string dir = outputDir();
    writeExr(dir + "/all.exr", frame(), OutputSettings{}, {}, 1);
    const Channels all = readChannels(dir + "/all.exr");
    ASSERT_EQ(all.names.size(), std::size_t(kFrameChannelCount)); // no raw layer: not denoised

    struct Case {
        unsigned layers;
        std::vector<std::string> channels;
    };
    const std::vector<Case> cases = {
        {bit(ExrLayer::Rgba) | bit(ExrLayer::Z), {"R", "G", "B", "A", "Z"}},
        {bit(ExrLayer::Rgba), {"R", "G", "B", "A"}},
        {bit(ExrLayer::N) | bit(ExrLayer::Iterations), {"N.X", "N.Y", "N.Z", "iterations.Y"}},
        {bit(ExrLayer::P) | bit(ExrLayer::Albedo), {"P.X", "P.Y", "P.Z", "albedo.R", "albedo.G", "albedo.B"}},
        {bit(ExrLayer::Z), {"Z"}},
    };
    for (const Case& c : cases) {
        OutputSettings o;
        o.layers = c.layers;
        const std::string path = dir + "/subset.exr";
        writeExr(path, frame(), o, {}, 1);
        const Channels sub = readChannels(path);
        std::vector<std::string> names = sub.names;
        std::vector<std::string> expected = c.channels;
        std::sort(names.begin(), names.end()); // OIIO may reorder channels (alphabetically in the file)
        std::sort(expected.begin(), expected.end());
        EXPECT_EQ(names, expected) << "layers " << c.layers;
        for (const std::string& name : sub.names) {
            EXPECT_EQ(sub.types.at(name), all.types.at(name)) << name;
            EXPECT_TRUE(bitwiseEqual(sub.values.at(name), all.values.at(name))) << name;
        }
    }
}

TEST(ExrLayers, EachLosslessCompressionRoundTripsBitwise)
{
    const std::string dir = outputDir();
    const Framebuffer& fb = frame();
    for (const char* compression : {"none", "rle", "zips", "zip", "piz", "zips:1", "zip:9"}) {
        OutputSettings o;
        o.compression = compression;
        const std::string path = dir + "/compression.exr";
        writeExr(path, fb, o, {}, 1);
        const Channels back = readChannels(path);
        const std::string name = std::string(compression).substr(0, std::string(compression).find(':'));
        EXPECT_EQ(back.compression.substr(0, back.compression.find(':')), name) << compression;
        ASSERT_EQ(back.names.size(), std::size_t(kFrameChannelCount)) << compression;
        for (int c = 0; c < kFrameChannelCount; ++c) {
            const bool half = back.types.at(kChannelNames[c]) == OIIO::TypeDesc::HALF;
            std::vector<float> expected;
            for (float v : fb.planes[c]) expected.push_back(half ? float(Imath::half(v)) : v);
            EXPECT_TRUE(bitwiseEqual(back.values.at(kChannelNames[c]), expected))
                << compression << " " << kChannelNames[c];
        }
    }
}

TEST(ExrLayers, LossyCompressionOfTheHalfLayersWrites)
{
    OutputSettings o;
    o.layers = bit(ExrLayer::Rgba) | bit(ExrLayer::Albedo);
    o.compression = "b44";
    const std::string path = outputDir() + "/b44.exr";
    writeExr(path, frame(), o, {}, 1);
    const Channels back = readChannels(path);
    EXPECT_EQ(back.compression, "b44");
    EXPECT_EQ(back.names.size(), 7u);
}

} // namespace hamilton::render
