#include "render/framebuffer.h"

#include <cstring>

namespace hamilton::render {

Framebuffer::Framebuffer(int width_, int height_) : width(width_), height(height_)
{
    for (int c = 0; c < kChannelCount; ++c)
        planes[c].assign(pixelCount(), c == int(Channel::Z) ? kFarDepth : 0.0f);
}

Framebuffer::Framebuffer(int width_, int height_, Uninitialised) : width(width_), height(height_)
{
    for (int c = 0; c < kChannelCount; ++c) planes[c].resize(pixelCount());
}

void Framebuffer::reshape(int width_, int height_, Uninitialised)
{
    denoised = false;
    width = width_;
    height = height_;
    for (int c = 0; c < kChannelCount; ++c) planes[c].resize(pixelCount()); // default-init: no fill
}

bool Framebuffer::isIdentical(const Framebuffer& other) const
{
    if (width != other.width || height != other.height || denoised != other.denoised) return false;
    const int channels = denoised ? kChannelCount : kFrameChannelCount; // raw planes: unspecified unless denoised
    for (int c = 0; c < channels; ++c)
        if (planes[c].size() != other.planes[c].size() ||
            std::memcmp(planes[c].data(), other.planes[c].data(), planes[c].size() * sizeof(float)) != 0)
            return false;
    return true;
}

std::ostream& operator<<(std::ostream& os, const Framebuffer& fb)
{
    return os << "Framebuffer(" << fb.width << "x" << fb.height << ", " << kChannelCount
              << " channels)";
}

} // namespace hamilton::render
