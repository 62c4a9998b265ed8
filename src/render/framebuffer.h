#pragma once
/// \file framebuffer.h
/// The AOV framebuffer of one frame: planar float channels, row-major with row 0 at
/// the top of the image (as EXR stores it).

#include "util/memory.h"

#include <array>
#include <cstddef>
#include <limits>
#include <memory>
#include <new>
#include <utility>
#include <ostream>
#include <vector>

namespace hamilton::render {

/// The channels of a Hamilton frame, in the order they are written to EXR.
enum class Channel : int {
    R, G, B, A,          ///< color, premultiplied by A (linear RGB)
    Z,                   ///< camera distance along the ray, world units (kFarDepth on background)
    NX, NY, NZ,          ///< world-space unit normal (0 on background)
    PX, PY, PZ,          ///< world-space position, world units (0 on background)
    AlbedoR, AlbedoG, AlbedoB, ///< surface color before lighting (0 on background)
    Iterations,          ///< smooth escape count at the hit (0 on background)
    RawR, RawG, RawB,    ///< the beauty before the denoiser (render.denoise; Framebuffer::denoised)
    Count
};

constexpr int kChannelCount = int(Channel::Count);
/// The channels every frame holds: all but the raw ones, which only a denoised frame
/// has (Framebuffer::denoised).
constexpr int kFrameChannelCount = int(Channel::RawR);

/// EXR channel names, indexed by Channel.
constexpr std::array<const char*, kChannelCount> kChannelNames = {
    "R", "G", "B", "A", "Z", "N.X", "N.Y", "N.Z", "P.X", "P.Y", "P.Z",
    "albedo.R", "albedo.G", "albedo.B", "iterations.Y", "raw.R", "raw.G", "raw.B"};

/// Z of background pixels: the largest finite float (world units), so that depth
/// compositing treats the background as infinitely far and no NaN/inf enters a file.
constexpr float kFarDepth = std::numeric_limits<float>::max();

/// An allocator that default-initialises (leaves floats uninitialised), so that a
/// renderer can allocate a frame's planes and let its tiles write (and fault in) the
/// pages in parallel, once, instead of zeroing 60 bytes per pixel serially first;
/// large planes come on huge pages (memory.h) unless `HugePages` is false.
template <typename T, bool HugePages = true>
struct DefaultInitAllocator : std::allocator<T> {
    template <typename U>
    struct rebind {
        using other = DefaultInitAllocator<U, HugePages>;
    };
    DefaultInitAllocator() = default;
    template <typename U>
    DefaultInitAllocator(const DefaultInitAllocator<U, HugePages>&) noexcept {}
    T* allocate(std::size_t n)
    {
        if (HugePages) return static_cast<T*>(allocateLarge(n * sizeof(T)));
        return std::allocator<T>::allocate(n);
    }
    void deallocate(T* p, std::size_t n) noexcept
    {
        if (HugePages)
            freeLarge(p);
        else
            std::allocator<T>::deallocate(p, n);
    }
    template <typename U>
    void construct(U* p) noexcept
    {
        ::new (static_cast<void*>(p)) U;
    }
    template <typename U, typename... Args>
    void construct(U* p, Args&&... args)
    {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};

/// One channel: width × height floats, row-major, row 0 at the top.
using Plane = std::vector<float, DefaultInitAllocator<float>>;
/// A plane on ordinary pages: for scratch planes that live a few milliseconds, whose
/// huge pages the kernel compacts memory for on first touch (THP "madvise" defrag: the
/// denoiser's planes on huge pages cost 1.0 s of system time at 1920×1080, on
/// ordinary pages a tenth of it).
using ScratchPlane = std::vector<float, DefaultInitAllocator<float, false>>;

/// A width × height image of kChannelCount float planes.
struct Framebuffer {
    int width = 0;
    int height = 0;
    std::array<Plane, kChannelCount> planes;
    /// Whether the denoiser rewrote R, G, B (denoise.h): the raw planes then hold the
    /// beauty before it; otherwise their values are unspecified and no file holds them.
    bool denoised = false;

    /// Tag for the constructor that leaves the planes uninitialised.
    struct Uninitialised {};

    Framebuffer() = default;
    /// A cleared framebuffer: background values everywhere (Z = kFarDepth, others 0).
    Framebuffer(int width_, int height_);
    /// Planes of the right size with unspecified values: the caller writes every value.
    Framebuffer(int width_, int height_, Uninitialised);

    /// Makes this a width × height framebuffer with unspecified values, keeping the
    /// planes' memory (already faulted in) when the pixel count is unchanged.
    void reshape(int width_, int height_, Uninitialised);

    std::size_t pixelCount() const { return std::size_t(width) * std::size_t(height); }
    std::size_t index(int x, int y) const { return std::size_t(y) * std::size_t(width) + std::size_t(x); }

    float& at(Channel c, int x, int y) { return planes[int(c)][index(x, y)]; }
    float at(Channel c, int x, int y) const { return planes[int(c)][index(x, y)]; }
    Plane& plane(Channel c) { return planes[int(c)]; }
    const Plane& plane(Channel c) const { return planes[int(c)]; }

    /// Bitwise equality of every plane (the raw ones where both are denoised), the
    /// thread-count determinism test.
    bool isIdentical(const Framebuffer& other) const;
};

std::ostream& operator<<(std::ostream& os, const Framebuffer& fb);

} // namespace hamilton::render
