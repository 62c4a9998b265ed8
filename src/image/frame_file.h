#pragma once
/// \file frame_file.h
/// The frame file's own I/O, behind a small interface so that only src/image calls
/// OpenImageIO: writing the multi-layer EXR from an interleaved buffer the caller
/// laid out, and reading back what `--resume` and `hamilton farm status` ask of a
/// frame on disk (its identity and whether its pixels read whole).

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace hamilton::image {

/// One channel of an interleaved layered image.
struct LayerChannel {
    std::string name;  ///< "R", "Z", "N.X", ...
    bool half = false; ///< 16-bit half, else 32-bit float
};

/// A multi-channel image, rows from the top, interleaved in the channels' own types
/// (`pixels`), except the float channels given as planes of their own (`planes`:
/// width × height floats each, written from where they are, with no copy; OpenEXR
/// writes a channel only from data of its own type, so half channels are always
/// interleaved).
struct LayeredImage {
    int width = 0;
    int height = 0;
    std::vector<LayerChannel> channels;
    int alphaChannel = -1;  ///< index of A, or -1
    int depthChannel = -1;  ///< index of Z, or -1
    /// width × height pixels of the channels without a plane, interleaved in order.
    const unsigned char* pixels = nullptr;
    /// Empty, or one per channel: the float channel's plane, or nullptr (interleaved).
    std::vector<const float*> planes;
    std::string compression = "zips:1";     ///< OIIO's name[:level]
    int threads = 1;                        ///< OpenEXR's compression threads
    std::vector<std::pair<std::string, std::string>> strings;  ///< header attributes
    std::vector<std::pair<std::string, int>> ints;             ///< header attributes
};

/// Writes `image` as one scanline OpenEXR file at `path` through AtomicOutput
/// (one write call, no conversion). Throws IoError "cannot write 'PATH': REASON".
void writeLayers(const std::string& path, const LayeredImage& image);

/// What a frame file says about itself.
struct FrameStamp {
    bool readable = false;  ///< it opened and every pixel read back
    int width = 0, height = 0;
    std::optional<int> frame;   ///< "hamilton:frame" (int, or a number in text)
    std::string sceneHash;      ///< "hamilton:scene_hash"
    std::string renderMode;     ///< "hamilton:render_mode"
    std::string preview;        ///< "hamilton:preview": the preview written with the frame, or ""
};

/// Reads the header of `path` and, when `readPixels`, every pixel. The stamp comes
/// from the header attributes (EXR, PNG) or from the `key=value` words of
/// ImageDescription (JPEG, TIFF; writeBeauty writes both). A missing, unreadable or
/// cut-short file gives readable = false and no error (a JPEG must also end with its
/// EOI marker: libjpeg reads a cut-short one without error).
FrameStamp readFrameStamp(const std::string& path, bool readPixels = true);

/// A header attribute of `path` as text (a float as "%g"), or nothing when the file
/// or the attribute is missing.
std::optional<std::string> readHeaderAttribute(const std::string& path, const std::string& name);

} // namespace hamilton::image
