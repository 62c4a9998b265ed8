#pragma once
/// \file framebuffer.h
/// The AOV framebuffer of one frame: planar float channels, row-major with row 0 at
/// the top of the image (as EXR stores it).

#include <array>
#include <cstddef>
#include <limits>
#include <ostream>
#include <vector>

namespace hamilton::render {

/// The channels of a Hamilton frame, in the order they are written to EXR.
enum class Channel : int {
    R, G, B, A,          ///< colour, premultiplied by A (linear RGB)
    Z,                   ///< camera distance along the ray, world units (kFarDepth on background)
    NX, NY, NZ,          ///< world-space unit normal (0 on background)
    PX, PY, PZ,          ///< world-space position, world units (0 on background)
    AlbedoR, AlbedoG, AlbedoB, ///< surface colour before lighting (0 on background)
    Iterations,          ///< smooth escape count at the hit (0 on background)
    Count
};

constexpr int kChannelCount = int(Channel::Count);

/// EXR channel names, indexed by Channel.
constexpr std::array<const char*, kChannelCount> kChannelNames = {
    "R", "G", "B", "A", "Z", "N.X", "N.Y", "N.Z", "P.X", "P.Y", "P.Z",
    "albedo.R", "albedo.G", "albedo.B", "iterations.Y"};

/// Z of background pixels: the largest finite float (world units), so that depth
/// compositing treats the background as infinitely far and no NaN/inf enters a file.
constexpr float kFarDepth = std::numeric_limits<float>::max();

/// A width × height image of kChannelCount float planes.
struct Framebuffer {
    int width = 0;
    int height = 0;
    std::array<std::vector<float>, kChannelCount> planes;

    Framebuffer() = default;
    /// A cleared framebuffer: background values everywhere (Z = kFarDepth, others 0).
    Framebuffer(int width_, int height_);

    std::size_t pixelCount() const { return std::size_t(width) * std::size_t(height); }
    std::size_t index(int x, int y) const { return std::size_t(y) * std::size_t(width) + std::size_t(x); }

    float& at(Channel c, int x, int y) { return planes[int(c)][index(x, y)]; }
    float at(Channel c, int x, int y) const { return planes[int(c)][index(x, y)]; }
    std::vector<float>& plane(Channel c) { return planes[int(c)]; }
    const std::vector<float>& plane(Channel c) const { return planes[int(c)]; }

    /// Bitwise equality of every plane (the thread-count determinism test).
    bool isIdentical(const Framebuffer& other) const;
};

std::ostream& operator<<(std::ostream& os, const Framebuffer& fb);

} // namespace hamilton::render
