/// \file exr_output.cpp
/// writeExr (declared in renderer.h): the framebuffer as one multi-channel EXR.

#include "core/atomic_file.h"
#include "core/error.h"
#include "render/renderer.h"

#include <OpenImageIO/imageio.h>

#include <memory>

namespace hamilton::render {

namespace {

bool isHalfChannel(int c)
{
    return c <= int(Channel::A) || c == int(Channel::AlbedoR) || c == int(Channel::AlbedoG) ||
           c == int(Channel::AlbedoB);
}

} // namespace

void writeExr(const std::string& path, const Framebuffer& fb,
              const std::vector<std::pair<std::string, std::string>>& stringAttributes, int frame)
{
    if (fb.width <= 0 || fb.height <= 0)
        throw ValueError("writeExr: empty framebuffer for " + path);
    OIIO::ImageSpec spec(fb.width, fb.height, kChannelCount, OIIO::TypeDesc::FLOAT);
    spec.channelnames.clear();
    spec.channelformats.clear();
    for (int c = 0; c < kChannelCount; ++c) {
        spec.channelnames.emplace_back(kChannelNames[c]);
        spec.channelformats.push_back(isHalfChannel(c) ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
    }
    spec.alpha_channel = int(Channel::A);
    spec.z_channel = int(Channel::Z);
    spec.attribute("compression", "zip");
    spec.attribute("oiio:ColorSpace", "Linear");
    spec.attribute("hamilton:frame", frame);
    for (const auto& [key, value] : stringAttributes) spec.attribute("hamilton:" + key, value);

    // Interleave the planes (OIIO converts each channel to its format on write).
    std::vector<float> pixels(fb.pixelCount() * kChannelCount);
    for (std::size_t i = 0; i < fb.pixelCount(); ++i)
        for (int c = 0; c < kChannelCount; ++c) pixels[i * kChannelCount + c] = fb.planes[c][i];

    AtomicOutput out(path);
    std::unique_ptr<OIIO::ImageOutput> writer = OIIO::ImageOutput::create(out.temporaryPath());
    if (!writer) throw IoError("cannot write " + path + ": " + OIIO::geterror());
    if (!writer->open(out.temporaryPath(), spec))
        throw IoError("cannot write " + path + ": " + writer->geterror());
    if (!writer->write_image(OIIO::TypeDesc::FLOAT, pixels.data()))
        throw IoError("cannot write " + path + ": " + writer->geterror());
    if (!writer->close()) throw IoError("cannot write " + path + ": " + writer->geterror());
    writer.reset();
    out.commit();
}

} // namespace hamilton::render
