#pragma once
/// \file compare.h
/// Image comparison with idiff's thresholds (`hamilton diff`): per-channel,
/// per-layer and overall error statistics, a pass/warn/fail verdict, a heat map of
/// the difference, and SSIM on luminance as a perceptual metric.
///
/// **Error of one value.** e = |a − b| in double precision, except for
/// non-finite values: two equal infinities (the +inf of a depth background, say)
/// and two NaNs count as equal (e = 0); any other pair with a non-finite value
/// (inf against a number, +inf against −inf, NaN against a number) has e = +inf, so
/// it exceeds every threshold, and the mean, RMS and maximum become +inf.
///
/// **Thresholds** (idiff's meaning): a value *fails* when e > fail and *warns* when
/// e > warn (an error equal to the threshold passes). A pixel fails (warns) when
/// any compared channel does. The comparison fails when the number of failing
/// pixels exceeds failPercent % of all pixels (count · 100 > failPercent · N) or
/// when any e > hardFail; otherwise it warns when the warning pixels exceed
/// warnPercent % or any e > hardWarn; otherwise it passes. Unlike idiff 2.4.7 the
/// warning verdict is returned whenever it applies.
///
/// **Layers** group channels by the prefix before the last '.' ("N.X", "N.Y",
/// "N.Z" form layer "N"); undotted R, G, B, A form layer "RGBA", and any other
/// undotted channel ("Z", "Y") is a layer of its own.
///
/// **PSNR** = 10 log10(1 / MSE) dB with peak value 1 (images normalised to
/// [0, 1]; for HDR or depth channels it is only a relative figure); +inf when
/// identical.
///
/// **The summary row "all"**: its maximum and its warning and failing pixels are
/// over every compared channel (they decide the verdict). Its mean, RMS and PSNR
/// are over the colour channels compared (isColorChannel: R, G, B, A, Y, and
/// LAYER.R/G/B/A such as albedo.R) when there is one, since depth, position,
/// normals and iteration counts are in other units; else over every compared
/// channel, leaving out the values where a background value (isBackgroundValue)
/// differs, so that a silhouette against the far depth (3.4e38 apart) does not set
/// them. ErrorStats::averaged names the channels they are over.

#include "util/error.h"
#include "image/image_io.h"

#include <cstddef>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

namespace hamilton::image {

/// Thresholds with idiff's names and defaults (absolute errors; percentages of
/// all pixels).
struct Thresholds {
    double fail = 1e-6;
    double failPercent = 0;
    double hardFail = std::numeric_limits<double>::infinity();
    double warn = 1e-6;
    double warnPercent = 0;
    double hardWarn = std::numeric_limits<double>::infinity();
};

std::ostream& operator<<(std::ostream& os, const Thresholds& t);

/// The outcome of a comparison; the values are `hamilton diff`'s exit codes.
enum class Verdict : int { Pass = 0, Warn = 1, Fail = 2 };

/// "PASS", "WARN", "FAIL".
const char* verdictName(Verdict v);
std::ostream& operator<<(std::ostream& os, Verdict v);

/// Error statistics over one channel, one layer, or all compared channels.
struct ErrorStats {
    std::string name;                   ///< the channel, the layer, or "all"
    std::vector<std::string> channels;  ///< the channels it covers
    double mean = 0;                    ///< mean of e over pixels and channels
    double rms = 0;                     ///< sqrt(mean of e²)
    double max = 0;                     ///< largest e
    int maxX = -1, maxY = -1;           ///< its first pixel in scan order, x from the left, y from the top (-1: all zero)
    std::string maxChannel;             ///< and its channel
    double psnr = std::numeric_limits<double>::infinity();  ///< 10 log10(1/MSE), dB
    /// The channels mean, RMS and PSNR are over: `channels`, except in the summary
    /// row "all" (see above).
    std::vector<std::string> averaged;
    /// Values left out of mean, RMS and PSNR for a background difference (the
    /// summary row without colour channels only; else 0).
    std::size_t backgroundValues = 0;
    std::size_t warnPixels = 0;         ///< pixels with some e > warn
    std::size_t failPixels = 0;         ///< pixels with some e > fail
    double warnPercent = 0;             ///< 100 · warnPixels / pixels
    double failPercent = 0;             ///< 100 · failPixels / pixels
};

std::ostream& operator<<(std::ostream& os, const ErrorStats& s);

/// What to compare and how.
struct CompareOptions {
    Thresholds thresholds;
    /// Channels to compare, each a channel name ("R") or a layer name ("N" selects
    /// N.X, N.Y, N.Z); empty compares every channel, and then both images must
    /// have the same channel set.
    std::vector<std::string> channels;
    /// Compute SSIM (when R, G, B or Y are compared and the image is 11×11 or larger).
    bool ssim = true;
};

/// The result of comparing two images of the same size.
struct Comparison {
    int width = 0;
    int height = 0;
    std::vector<ErrorStats> channels;  ///< one per compared channel, in A's order
    std::vector<ErrorStats> layers;    ///< one per layer, in order of first channel
    ErrorStats all;                    ///< every compared channel
    /// Mean SSIM of luminance (ssim()); NaN when not computed.
    double ssim = std::numeric_limits<double>::quiet_NaN();
    Verdict verdict = Verdict::Pass;
    /// Why the verdict, e.g. "4800 pixels (25%) over --fail 0.1, more than
    /// --failpercent 10"; for a pass "max error 0 <= --warn 1e-06".
    std::string reason;
    /// Per pixel (row-major from the top), the largest e over the compared channels.
    std::vector<float> errorMap;
    /// Per layer (in the order of `layers`), per pixel the largest e over the
    /// layer's channels, for heat maps: +inf where a differing value is a
    /// background value (isBackgroundValue), so that a silhouette against the far
    /// depth saturates the map instead of setting its scale.
    std::vector<std::vector<float>> layerErrorMaps;

    std::size_t pixelCount() const { return std::size_t(width) * std::size_t(height); }
};

/// Two inputs cannot be compared: a missing or unreadable file, different sizes,
/// different channel sets, a missing frame. `hamilton diff` exits with code 3.
/// what() is "cannot compare: " + reason().
class IncomparableError : public Error {
public:
    explicit IncomparableError(const std::string& reason)
        : Error("cannot compare: " + reason), mReason(reason) {}
    const std::string& reason() const { return mReason; }

private:
    std::string mReason;
};

/// The layer a channel belongs to (see the file comment): "N.X" → "N", "R" → "RGBA",
/// "Z" → "Z", "a.b.c" → "a.b".
std::string layerOf(const std::string& channel);

/// Throws IncomparableError "NAME_A is WxH, NAME_B is WxH" unless the two sizes
/// (pixels) are the same.
void checkSameSize(int widthA, int heightA, int widthB, int heightB, const std::string& nameA,
                   const std::string& nameB);

/// Compares `a` with `b`. `nameA` and `nameB` name them in messages. Throws
/// IncomparableError "NAME_A is WxH, NAME_B is WxH" for different sizes,
/// "channels differ: only in NAME_A: Z; only in NAME_B: N.X" for different channel
/// sets, "channel Q is not in NAME" for a requested channel that is missing.
Comparison compareImages(const FloatImage& a, const FloatImage& b, const CompareOptions& options,
                         const std::string& nameA = "A", const std::string& nameB = "B");

/// The error of one pair of values (see the file comment).
double valueError(float a, float b);

/// Luminance for SSIM: Y = 0.2126 R + 0.7152 G + 0.0722 B (Rec. 709 / sRGB
/// primaries) of the linear values clamped to [0, 1], or the channel Y clamped
/// when there is no R, G, B. Throws ValueError when there is neither.
std::vector<float> ssimLuminance(const FloatImage& image);

/// Mean SSIM (Wang, Bovik, Sheikh, Simoncelli: "Image quality assessment: from
/// error visibility to structural similarity", IEEE TIP 13(4), 2004, eq. 13 and
/// 17): SSIM(x, y) = (2 μx μy + C1)(2 σxy + C2) / ((μx² + μy² + C1)(σx² + σy² + C2))
/// with local statistics under an 11×11 circular Gaussian window of σ = 1.5 pixels
/// (normalised to sum 1), C1 = (0.01 L)², C2 = (0.03 L)², dynamic range L = 1,
/// averaged over every window position that lies wholly inside the image (the
/// "valid" region of the authors' ssim_index.m). `x` and `y` are width × height
/// planes. Returns NaN for an image smaller than 11×11.
double meanSsim(const std::vector<float>& x, const std::vector<float>& y, int width, int height);

/// A value that stands for "nothing here" rather than a measurement: non-finite,
/// or of magnitude FLT_MAX (3.4028235e38, the depth Hamilton's EXR holds where no
/// ray hit). Heat maps leave such values out of their scale.
bool isBackgroundValue(float v);

/// Whether `channel` holds a colour (R, G, B, A, Y, or LAYER.R/G/B/A such as
/// albedo.R): the channels the summary row's mean, RMS and PSNR are over.
bool isColorChannel(const std::string& channel);

/// **Heat maps.** Each layer (channel group: RGBA, Z, N, P, albedo, …) has its own
/// scale, because the layers' units differ (a depth error of 0.01 world units and a
/// color error of 0.01 are not alike). The default scale of a layer is the largest
/// error over its finite, non-background values (layerErrorMaps), or 1 when that is
/// 0 (equal layers stay black). A pixel of the combined map shows the largest
/// e_layer / scale_layer over the layers, mapped through OIIO's "inferno" color
/// map with 0 → black and 1 → the brightest color (larger values and +inf
/// saturate). Channels R, G, B in [0, 1], display-referred (sRGB-encoded).
std::vector<double> heatScales(const Comparison& comparison);

/// The combined heat map with one scale per layer (`scales` in the order of
/// comparison.layers).
FloatImage heatMap(const Comparison& comparison, const std::vector<double>& scales);
/// The combined heat map with the same scale for every layer (`--diff-scale`).
FloatImage heatMap(const Comparison& comparison, double scale);
/// The heat map of layer `layer` (an index into comparison.layers) alone.
FloatImage layerHeatMap(const Comparison& comparison, size_t layer, double scale);

/// Writes the combined heat map to `path`: ".png" (any 8-bit format) gets the
/// display colors; ".exr" gets R, G, B linearised (inverse sRGB, so an EXR viewer
/// shows the same colors) plus the raw per-pixel error as channel "error.Y".
void writeDiffImage(const Comparison& comparison, const std::vector<double>& scales, const std::string& path);

/// Error as the eye sees it (linear RMSE lives in the highlights, the eye sees the
/// shadows): R, G, B of both images (premultiplied, so "over black") clamped to
/// [0, 1] and sRGB-encoded, in 1/255 of the 8-bit range, over the pixels the
/// reference covers (A > 0; every pixel when it has no A).
struct DisplayError {
    double rms = 0;      ///< over every covered pixel's three channels
    /// The 99th percentile (nearest rank) of the blocks' RMS, each over all its pixels
    /// (what the eye sees of the patch), over the blocks holding a covered pixel.
    double p99Block = 0;
    std::size_t pixels = 0, blocks = 0; ///< covered pixels; blocks holding one
};

/// displayError of `image` against `reference` (same size; R, G, B required), in
/// blocks of `block` × `block` pixels. Throws IncomparableError on a size or
/// channel mismatch.
DisplayError displayError(const FloatImage& reference, const FloatImage& image, int block = 8);

/// A comparison's SSIM as people read it: the number, or "n/a" where it has none
/// (no R, G, B compared, e.g. --channels Z), never "nan".
std::string ssimText(double ssim);

} // namespace hamilton::image
