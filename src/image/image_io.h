#pragma once
/// \file image_io.h
/// A plain float image in memory, read from any format OpenImageIO reads, and the
/// few writers and conversions `hamilton diff` needs (EXR and PNG outputs, the
/// display transform of its HTML report, PNG bytes for data URIs).

#include <cstddef>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace hamilton::image {

/// An image of float channels, interleaved, rows from the top. Channel names are
/// those of the file (EXR: "R", "G", "B", "A", "Z", "N.X", ...).
struct FloatImage {
    int width = 0;
    int height = 0;
    std::vector<std::string> channels;
    std::vector<float> pixels;  ///< width * height * channels.size() values

    FloatImage() = default;
    /// A width x height image with the given channels, every value `fill`.
    FloatImage(int w, int h, std::vector<std::string> names, float fill = 0.0f);

    int channelCount() const { return int(channels.size()); }
    size_t pixelCount() const { return size_t(width) * size_t(height); }
    /// The index of the channel called `name`, or -1.
    int channelIndex(const std::string& name) const;

    float& at(int x, int y, int c) { return pixels[(size_t(y) * width + x) * channels.size() + c]; }
    float at(int x, int y, int c) const
    {
        return pixels[(size_t(y) * width + x) * channels.size() + c];
    }
};

/// "160x120 R,G,B,A".
std::ostream& operator<<(std::ostream& os, const FloatImage& image);

/// Reads subimage 0, MIP level 0 of `path` as float (any OIIO format; the data
/// window's size is the image size). Throws IoError "cannot read 'PATH': REASON"
/// ("no such file" when it does not exist).
FloatImage readImage(const std::string& path);

/// The size (pixels) of subimage 0's data window, as `path`'s header declares
/// it; no pixel is read. Throws IoError as readImage.
struct ImageSize {
    int width = 0, height = 0;
};
ImageSize readImageSize(const std::string& path);

/// Writes `image` to `path` through hamilton::AtomicOutput; the format follows the
/// extension. EXR is written as float with ZIP compression; 8-bit formats (PNG)
/// get the values clamped to [0, 1] and quantised as they are (apply
/// displayImage() first for a viewable picture). Throws IoError.
void writeImage(const FloatImage& image, const std::string& path);

/// The display transform of reports: RGB taken from channels R, G, B (or the first
/// channel as grey when there is no R, G, B; alpha is ignored, since Hamilton's
/// color is premultiplied, i.e. already composited over black), clamped to
/// [0, 1], then encoded with the sRGB transfer function (IEC 61966-2-1). The result
/// has channels R, G, B with values in [0, 1].
FloatImage displayImage(const FloatImage& image);

/// The sRGB encoding of one linear value in [0, 1] (IEC 61966-2-1).
float srgbEncode(float linear);

/// Scales `image` down (box filter, whole-pixel factor) so that its width is at
/// most `maxWidth`; returns it unchanged when already small enough.
FloatImage shrinkToWidth(const FloatImage& image, int maxWidth);

/// PNG bytes (8 bits per channel) of `image` (values clamped to [0, 1]).
std::vector<unsigned char> encodePng(const FloatImage& image);

/// RFC 4648 base64 of `bytes` (with '=' padding), for data: URIs.
std::string base64Encode(const std::vector<unsigned char>& bytes);

} // namespace hamilton::image
