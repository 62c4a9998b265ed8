#pragma once
/// \file oiio_door.h
/// The door to OpenImageIO. Debian's OpenImageIO pulls in some 240 shared
/// libraries (OpenCV, FFmpeg, GDAL, libheif, ...), and loading them cost every
/// `hamilton` process a noticeable part of a second before main (docs/DESIGN.md §1).
/// So no Hamilton program links it:
/// the few OpenImageIO operations src/image needs live in a module,
/// libhamilton_oiio.so (src/image/oiio/module.cpp), opened with dlopen the first
/// time one of them is called. EXR frames never open it: they are written and read
/// with OpenEXR directly (frame_file.cpp).
///
/// The module is plain codec: it reads, writes, resizes, color-maps and draws
/// text, and returns failures as text. Everything with a policy — atomic outputs,
/// read-back checks, error messages, the display transform — stays on this side,
/// so the module links nothing of Hamilton's and shares no state with it.
///
/// Where the module is looked for, in order: $HAMILTON_OIIO_MODULE (a path); the
/// running executable's folder; its ../lib/hamilton; the build folder the program
/// was built in. docs/DESIGN.md §1 (the rule on src/image) says why a module.

#include "image/image_io.h"

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace hamilton {
class AtomicOutput;
}

namespace hamilton::image::oiio {

/// Bumped whenever Door or the structs below change; the loader refuses a module
/// of another version (a stale build folder).
constexpr int kDoorVersion = 1;

/// What a file's header says: size, channels, format and its attributes.
struct Header {
    int width = 0;
    int height = 0;
    std::vector<std::string> channels;
    std::string format;     ///< OpenImageIO's format name: "openexr", "png", "jpeg", ...
    bool floating = false;  ///< the file's pixels are floating point (EXR, HDR)
    /// String, integer and float attributes as text (an int in decimal, a float as "%.9g").
    std::vector<std::pair<std::string, std::string>> attributes;

    /// The attribute called `name`, or nullptr.
    const std::string* attribute(const std::string& name) const
    {
        for (const auto& a : attributes)
            if (a.first == name) return &a.second;
        return nullptr;
    }
};

enum class PixelType { UInt8, UInt16, Half, Float };

/// How to store an interleaved float image.
struct WriteSpec {
    int width = 0;
    int height = 0;
    std::vector<std::string> channels;
    int alphaChannel = -1;
    PixelType type = PixelType::Float;
    std::vector<std::pair<std::string, std::string>> strings;  ///< header attributes
    std::vector<std::pair<std::string, int>> ints;             ///< header attributes
};

/// The module's operations. Each returns "" on success, else the reason in
/// OpenImageIO's words; none throws.
struct Door {
    int version = kDoorVersion;
    std::size_t size = sizeof(Door);
    /// The format that writes `path` (by its extension) and whether it stores alpha.
    std::string (*writerFor)(const std::string& path, std::string& format, bool& alpha);
    /// The header of `path`.
    std::string (*readHeader)(const std::string& path, Header& header);
    /// Subimage 0, MIP level 0 of `path`, every channel as float; also its header.
    std::string (*readPixels)(const std::string& path, FloatImage& image, Header& header);
    /// Writes `pixels` (spec.width × spec.height × channels floats) to `path`.
    std::string (*write)(const std::string& path, const WriteSpec& spec, const float* pixels);
    /// The same, as the bytes of a file of `format` ("png") in memory.
    std::string (*encode)(const std::string& format, const WriteSpec& spec, const float* pixels,
                          std::vector<unsigned char>& bytes);
    /// `in` resampled to width × height with `filter` ("lanczos3"), every channel.
    std::string (*resize)(const FloatImage& in, int width, int height, const std::string& filter, FloatImage& out);
    /// Values in [0, 1] (width × height, one channel) through the named color map
    /// ("inferno") to R, G, B.
    std::string (*colorMap)(const std::vector<float>& values, int width, int height, const std::string& map,
                             FloatImage& out);
    /// Draws `text` into `image` (3 channels; a label strip, since the image is copied
    /// in and out) with its baseline's left end at (x, y), in `font` at `size` pixels
    /// and `color`, clipped to the image.
    std::string (*drawText)(FloatImage& image, int x, int y, const std::string& text, int size,
                            const std::string& font, const float color[3]);
};

/// The module's door, opened on first use (thread-safe). Throws IoError naming
/// the places looked in when the module cannot be found or loaded.
const Door& door();

/// Encodes `pixels` in memory through the module (the format by `out.path()`'s
/// extension), writes the bytes to `out`'s temporary with AtomicOutput::writeBytes,
/// reads the file back and commits it. No codec writes to the disk itself: libpng
/// misses a failed write(2) and libjpeg exits the process on one. (Except TIFF:
/// OIIO 2.4's TIFF writer through memory omits ImageLength, so libtiff, which
/// reports a failed write, writes the temporary.) The file counts
/// only once it reads back whole, at spec's size and channel count. On failure an
/// IoError "cannot write 'PATH': REASON", in the system's words where write(2)
/// failed ("No space left on device", "File too large"); the temporary is removed.
void writeChecked(AtomicOutput& out, const WriteSpec& spec, const float* pixels);

/// door().readPixels, after its header: a file whose declared size, read as float,
/// needs more than half the physical memory (util::defaultMemoryLimitBytes) is
/// refused before any pixel is read, with its size and the limit, so that a small
/// file declaring a huge image (a hostile or broken header) cannot exhaust memory.
/// A PNG whose chunks do not fit the file is refused too (png_structure.h: libpng's
/// error path leaks inside OpenImageIO on one). Returns "" or the reason, as the
/// door's functions do.
std::string readPixelsWithin(const std::string& path, FloatImage& image, Header& header);

/// Whether this process has opened the module (tests: an EXR batch must not).
bool doorOpened();

/// The name under which the module exports its door (extern "C" const Door* NAME()).
constexpr const char* kDoorSymbol = "hamilton_oiio_door";

} // namespace hamilton::image::oiio
