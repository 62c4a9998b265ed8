#pragma once
/// \file frame_file.h
/// The frame file's own I/O, behind a small interface so that only src/image calls
/// OpenImageIO: writing the multi-layer EXR from an interleaved buffer the caller
/// laid out, and reading back what `--resume` and `hamilton farm status` ask of a
/// frame on disk (its identity and whether its pixels read whole).

#include <cstddef>
#include <memory>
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

/// The width of a late attribute of LayerStream that is a float, not a string.
constexpr int kLateFloat = 0;

/// writeLayers for an image that is never whole in memory: the file is opened with
/// the header of `image` (size, channels and which of them come as planes,
/// compression, threads, attributes; its pixels are not read), takes the rows a
/// band at a time, top to bottom (writeRows), and appears at `path` only when
/// finish() succeeded (AtomicOutput: destroyed before that, the temporary goes).
/// `late` (name, width) are attributes known only at the end. A width above 0 is a
/// string attribute: the header holds `width` spaces, and finish() writes the value
/// there, right-aligned (cut to `width`). Width kLateFloat is a float attribute
/// (what readers such as OpenImageIO and `oiiotool --info -v` show as a number): the
/// header holds 0, and finish() writes the value, a number as text, over its four
/// bytes. Throws IoError "cannot write 'PATH': REASON", ValueError for rows out of
/// order, a band laid out unlike the header or a late float value that is not a
/// number.
class LayerStream {
public:
    LayerStream(const std::string& path, const LayeredImage& image,
                std::vector<std::pair<std::string, int>> late = {});
    ~LayerStream();
    LayerStream(const LayerStream&) = delete;
    LayerStream& operator=(const LayerStream&) = delete;

    /// Rows [y0, y0 + band.height) of the image, y0 the first row not yet written:
    /// `band` is laid out as the header's image (band.width its width), its planes
    /// and pixels holding those rows only.
    void writeRows(const LayeredImage& band, int y0);
    /// Closes the file once every row is written, fills in the late attributes from
    /// `lateValues` (a missing string stays spaces, a missing float 0) and renames it
    /// into place.
    void finish(const std::vector<std::pair<std::string, std::string>>& lateValues = {});

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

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
