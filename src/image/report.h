#pragma once
/// \file report.h
/// The results of `hamilton diff` as data: one entry per compared pair (a frame of
/// a sequence, or the one pair), a JSON document, and an HTML page (previews
/// embedded as base64 PNG data URIs, so index.html alone shows everything) that
/// shows, per frame, an A/B toggle (click the picture, or press space, A or B, to
/// flip), A and B side by side, the combined heat map, one heat map per layer with
/// its scale, and the metrics table. With an image directory every picture is
/// also written at full size (sRGB PNG) to DIR/images/ and the previews link to
/// those files.
///
/// JSON numbers are written in the shortest form that reads back to the same
/// double (formatNumber, util/format.h); non-finite numbers, which JSON lacks, are
/// written as the strings "inf", "-inf" and "nan" (the PSNR of identical images is
/// "inf"). The HTML tables show six significant digits.

#include "image/compare.h"
#include "image/image_io.h"
#include "image/sequence.h"

#include <optional>
#include <string>
#include <vector>

namespace hamilton::image {

/// One compared pair.
struct FrameResult {
    std::optional<int> frame;              ///< absent for two single images
    std::string pathA, pathB;
    std::optional<Comparison> comparison;  ///< absent when the pair cannot be compared
    std::string error;                     ///< then why ("b.exr is 160x120, ...")
    /// Per layer of the comparison, the error shown at full heat-map brightness.
    std::vector<double> heatScales;

    /// 0 pass, 1 warn, 2 fail, 3 cannot compare.
    int exitCode() const { return comparison ? int(comparison->verdict) : 3; }
    /// "PASS", "WARN", "FAIL" or "ERROR".
    const char* status() const { return comparison ? verdictName(comparison->verdict) : "ERROR"; }
};

/// Reads the two images of `pair` and compares them: a missing side, an image that
/// does not read, or images that cannot be compared (sizes, channel sets) give a
/// result with `error` instead of a comparison, never an exception. The heat-map
/// scale of every layer is `diffScale` when given, else heatScales of the
/// comparison. The images
/// read are left in `a` and `b` (for the report's pictures).
FrameResult compareFramePair(const FramePair& pair, const CompareOptions& options, std::optional<double> diffScale,
                             std::optional<FloatImage>& a, std::optional<FloatImage>& b);

/// Counts of a set of results and the overall exit code (the largest of the frames').
struct Summary {
    int frames = 0, pass = 0, warn = 0, fail = 0, error = 0;
    int exitCode = 0;
    double largestError = -1; ///< the largest max error of a compared frame (−1: none compared)
    int largestErrorFrame = 0; ///< its frame
    /// "PASS", "WARN", "FAIL" or "ERROR", by exitCode.
    const char* verdict() const;
};

/// The counts of `results` and their exit code.
Summary summarize(const std::vector<FrameResult>& results);

/// Collects results and renders them as JSON and HTML.
class Report {
public:
    /// `embedImages`: keep tone-mapped PNGs of A, B and the heat maps for the HTML
    /// page (images wider than maxImageWidth pixels are shrunk to fit; the
    /// per-layer maps to a third of it). `imageDir` (the report's directory):
    /// add() also writes each picture at full size to imageDir/images/ (as
    /// fullSizeImageName names them) for the page to link to; "" writes none.
    Report(const std::string& inputA, const std::string& inputB, const Thresholds& thresholds,
           bool embedImages, int maxImageWidth = 800, const std::string& imageDir = "");

    /// Adds one pair. `a` and `b` (may be null when the pair cannot be compared) are
    /// the images as read; they are only used when images are embedded.
    void add(const FrameResult& result, const FloatImage* a, const FloatImage* b);

    const std::vector<FrameResult>& results() const { return mResults; }

    /// The JSON document: inputs, thresholds, frames (each with status, size,
    /// ssim, overall, layers, channels, reason or error), summary.
    std::string json() const;
    /// The HTML page (UTF-8, no external resources).
    std::string html() const;
    /// Writes DIR/index.html and DIR/report.json (atomically). Throws IoError.
    void write(const std::string& dir) const;

    /// The full-size picture of result `index` relative to the report's directory:
    /// "images/f0.A.png", "images/f0.B.png", "images/f0.diff.png" (the combined
    /// heat map; `what` = "diff") and "images/f0.diff.LAYER.png" (`what` =
    /// "diff.LAYER", characters other than letters, digits, '.', '-' and '_' as '_').
    static std::string fullSizeImageName(size_t index, const std::string& what);

private:
    struct Pictures {
        std::string a, b, heat;         ///< base64 PNG, empty when absent
        std::vector<std::string> layers; ///< per layer heat map, base64 PNG
        bool fullSize = false;           ///< full-size files were written
    };
    std::string mInputA, mInputB;
    Thresholds mThresholds;
    bool mEmbedImages;
    int mMaxImageWidth;
    std::string mImageDir;
    std::vector<FrameResult> mResults;
    std::vector<Pictures> mPictures;
};

} // namespace hamilton::image
