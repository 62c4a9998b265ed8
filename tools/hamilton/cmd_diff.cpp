// hamilton diff: compare two images or two sequences with idiff's thresholds.
// Argument parsing and printing only; the comparison lives in image/compare.h,
// the matching of sequences in image/sequence.h, the JSON/HTML report in
// image/report.h.

#include "commands.h"

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/format.h"
#include "util/frames.h"
#include "util/output_kind.h"
#include "util/printable.h"
#include "image/compare.h"
#include "image/image_io.h"
#include "image/report.h"
#include "image/sequence.h"

#include "arguments.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

namespace hamilton::cli {

namespace {

using image::IncomparableError;

const char* kDescription = R"(Compare two images (any format OpenImageIO reads) or two sequences: frame
patterns with # (one digit each) or %04d, or two directories whose image files
are matched by frame number (the last run of digits in the name).

Per channel, per layer (R,G,B,A form RGBA; N.X,N.Y,N.Z form N) and over all
compared channels it prints the mean, RMS and maximum absolute error (and where),
PSNR (peak 1), SSIM of luminance (Wang et al. 2004), and the pixels over --warn and
--fail. A value fails when its error > --fail (an error equal to it passes), a pixel
when any channel does; the comparison fails when more than --failpercent % of the
pixels fail or any error > --hardfail, else warns likewise with --warn,
--warnpercent, --hardwarn. Two equal infinities (or two NaNs) count as equal; any
other non-finite pair as an infinite error.

Exit codes: 0 pass, 1 warn, 2 fail, 3 cannot compare (missing or unreadable file,
different sizes or channel sets, a frame missing from one sequence, bad
arguments, an output that could not be written). A sequence exits with the worst
code of its frames.

--diff-image OUT writes the difference heat map: per pixel the largest error
over the compared channels, each layer (RGBA, Z, N, ...) scaled by its own
largest error over finite, non-background values (a far-depth 3.4e38 background
against a hit saturates the map but does not set its scale), black 0 to bright
yellow; --diff-scale X scales every layer at X instead. OUT ending .png gets an
8-bit PNG, .exr an EXR with the colors (linear) and the raw error as channel
error.Y; give the option twice to write both. For sequences OUT needs a frame
pattern.
--report DIR writes DIR/index.html (previews embedded as PNG; an A/B toggle:
click the picture or press space to flip, A or B to pick; one heat map per
layer with its scale; click a picture for its full-size PNG in DIR/images/) and
DIR/report.json. --json FILE writes the JSON alone ('-': to stdout, instead of
the table); JSON lacks infinities, so non-finite numbers are the strings "inf",
"-inf" and "nan" (the PSNR of identical images is "inf").
)";

void printStatsRow(std::ostream& os, const std::string& label, const image::ErrorStats& s)
{
    char buf[256];
    const std::string at =
        s.maxX >= 0 ? "(" + std::to_string(s.maxX) + "," + std::to_string(s.maxY) + ") " + s.maxChannel : "-";
    std::snprintf(buf, sizeof buf, "%-14s %12s %12s %12s  %-18s %9s %9zu %8s %9zu %8s\n", label.c_str(),
                  formatNumber(s.mean, 6).c_str(), formatNumber(s.rms, 6).c_str(), formatNumber(s.max, 6).c_str(),
                  at.c_str(), formatNumber(s.psnr, 4).c_str(), s.warnPixels, formatNumber(s.warnPercent, 4).c_str(),
                  s.failPixels, formatNumber(s.failPercent, 4).c_str());
    os << buf;
}

void printTable(std::ostream& os, const image::FrameResult& r)
{
    const image::Comparison& c = *r.comparison;
    os << "A: " << r.pathA << "\nB: " << r.pathB << "\n"
       << c.width << "x" << c.height << ", " << c.pixelCount() << " pixels, " << c.channels.size()
       << " channels compared\n";
    char header[256];
    std::snprintf(header, sizeof header, "%-14s %12s %12s %12s  %-18s %9s %9s %8s %9s %8s\n", "channel", "mean",
                  "rms", "max", "at (x,y)", "PSNR dB", ">warn", "%warn", ">fail", "%fail");
    os << header;
    for (const auto& s : c.channels) printStatsRow(os, s.name, s);
    for (const auto& s : c.layers) printStatsRow(os, "layer " + s.name, s);
    printStatsRow(os, "all", c.all);
    if (c.all.averaged != c.all.channels || c.all.backgroundValues > 0) {
        std::string over;
        for (const std::string& name : c.all.averaged) over += (over.empty() ? "" : ",") + name;
        os << "all: mean, rms and PSNR over " << (over.empty() ? "no channel" : over)
           << (c.all.averaged != c.all.channels ? " (the colour channels)" : "");
        if (c.all.backgroundValues > 0)
            os << ", leaving out " << c.all.backgroundValues << " background values (no hit in A or B)";
        os << "\n";
    }
    os << "SSIM (luminance, 11x11 Gaussian): "
       << (std::isfinite(c.ssim) ? formatNumber(c.ssim, 6) : "n/a (no R, G, B compared)") << "\n"
       << verdictName(c.verdict) << ": " << c.reason << "\n";
}

std::string frameLine(const image::FrameResult& r)
{
    char buf[512];
    if (!r.comparison) {
        std::snprintf(buf, sizeof buf, "frame %6d  ERROR  cannot compare: %s\n", r.frame.value_or(0),
                      r.error.c_str());
        return buf;
    }
    const image::Comparison& c = *r.comparison;
    std::snprintf(buf, sizeof buf,
                  "frame %6d  %-5s  max %-12s mean %-12s rms %-12s psnr %-8s >fail %zu (%s%%)  >warn %zu (%s%%)  "
                  "ssim %s\n",
                  r.frame.value_or(0), verdictName(c.verdict), formatNumber(c.all.max, 6).c_str(),
                  formatNumber(c.all.mean, 6).c_str(), formatNumber(c.all.rms, 6).c_str(),
                  formatNumber(c.all.psnr, 4).c_str(), c.all.failPixels, formatNumber(c.all.failPercent, 4).c_str(),
                  c.all.warnPixels, formatNumber(c.all.warnPercent, 4).c_str(), image::ssimText(c.ssim).c_str());
    return buf;
}

struct Options {
    std::string a, b;
    image::CompareOptions compare;
    std::vector<std::string> diffImages;
    std::optional<double> diffScale;
    std::string reportDir;
    std::string jsonPath;
};

int runComparisons(const Options& opt)
{
    // The pairs to compare, each with the error when one side is missing.
    const std::vector<image::FramePair> pairs = image::comparisonPairs(opt.a, opt.b);
    const bool sequence = pairs.empty() || pairs.front().frame.has_value();
    if (sequence)
        for (const std::string& d : opt.diffImages)
            if (!hasFramePattern(d))
                throw ValueError("--diff-image " + d + " needs a frame pattern (# or %04d) for sequences");
    const bool jsonToStdout = opt.jsonPath == "-";
    std::ostream& out = std::cout;
    // Outputs that would replace a file of another kind are refused before any work.
    if (!opt.jsonPath.empty() && !jsonToStdout) checkOutputTarget(opt.jsonPath, OutputKind::Json);
    if (!opt.reportDir.empty()) {
        checkOutputTarget(opt.reportDir + "/index.html", OutputKind::Html);
        checkOutputTarget(opt.reportDir + "/report.json", OutputKind::Json);
    }
    for (const std::string& d : opt.diffImages)
        for (const image::FramePair& p : pairs) {
            checkOutputTarget(p.frame ? expandFramePattern(d, *p.frame) : d, OutputKind::Image);
            if (!p.frame) break;
        }

    image::Report report(opt.a, opt.b, opt.compare.thresholds, !opt.reportDir.empty(), 800, opt.reportDir);
    for (const image::FramePair& p : pairs) {
        std::optional<image::FloatImage> a, b;
        const image::FrameResult r = image::compareFramePair(p, opt.compare, opt.diffScale, a, b);
        if (!r.comparison)
            std::cerr << "hamilton: cannot compare: "
                      << (p.frame ? "frame " + std::to_string(*p.frame) + ": " : std::string()) << r.error
                      << "\n";
        if (!jsonToStdout) {
            if (!sequence && r.comparison) printTable(out, r);
            if (sequence) out << frameLine(r) << std::flush;
        }
        if (r.comparison)
            for (const std::string& d : opt.diffImages) {
                const std::string path = p.frame ? expandFramePattern(d, *p.frame) : d;
                image::writeDiffImage(*r.comparison, r.heatScales, path);
                std::cerr << "hamilton: wrote " << printable(path) << "\n";
            }
        report.add(r, a ? &*a : nullptr, b ? &*b : nullptr);
    }

    const image::Summary s = image::summarize(report.results());
    if (sequence && !jsonToStdout) {
        out << "summary: " << countOf(s.frames, "frame") << ": " << s.pass << " pass, " << s.warn << " warn, " << s.fail
            << " fail, " << s.error << " cannot compare";
        if (s.largestError >= 0)
            out << "; largest error " << formatNumber(s.largestError, 6) << " in frame " << s.largestErrorFrame;
        out << "; " << s.verdict() << "\n";
    }
    if (jsonToStdout) out << report.json();
    else if (!opt.jsonPath.empty()) writeTextFile(opt.jsonPath, report.json(), OutputKind::Json);
    if (!opt.reportDir.empty()) {
        report.write(opt.reportDir);
        std::cerr << "hamilton: wrote " << printable(opt.reportDir) << "/index.html and " << printable(opt.reportDir)
                  << "/report.json\n";
    }
    return s.exitCode;
}

} // namespace

int runDiff(int argc, char** argv)
{
    Options opt;
    image::Thresholds& t = opt.compare.thresholds;
    CLI::App app(kDescription, "hamilton diff");
    app.add_option("A", opt.a, "first image, frame pattern or directory")->required();
    app.add_option("B", opt.b, "second image, frame pattern or directory")->required();
    app.add_option("--fail", t.fail, "a value fails when its absolute error exceeds this")->capture_default_str();
    app.add_option("--failpercent", t.failPercent, "allow this percentage of failing pixels")->capture_default_str();
    app.add_option("--hardfail", t.hardFail, "fail if any error exceeds this")->capture_default_str();
    app.add_option("--warn", t.warn, "a value warns when its absolute error exceeds this")->capture_default_str();
    app.add_option("--warnpercent", t.warnPercent, "allow this percentage of warning pixels")->capture_default_str();
    app.add_option("--hardwarn", t.hardWarn, "warn if any error exceeds this")->capture_default_str();
    app.add_option("--channels", opt.compare.channels, "channels or layers to compare (R,G,B,A,N); default all")
        ->delimiter(',');
    app.add_option("--diff-image", opt.diffImages, "write the difference heat map (.exr or .png; repeatable)");
    app.add_option("--diff-scale", opt.diffScale, "the error shown brightest in heat maps, every layer (default: each layer's largest)");
    app.add_option("--report", opt.reportDir, "write DIR/index.html and DIR/report.json");
    app.add_option("--json", opt.jsonPath, "write the JSON report to FILE ('-': stdout)");
    app.add_flag("!--no-ssim", opt.compare.ssim, "skip SSIM");
    if (auto code = parseArguments(app, argc, argv, "diff", 3)) return *code;
    try {
        for (auto [name, value] : {std::pair<const char*, double>{"--fail", t.fail}, {"--warn", t.warn},
                                   {"--failpercent", t.failPercent}, {"--warnpercent", t.warnPercent},
                                   {"--hardfail", t.hardFail}, {"--hardwarn", t.hardWarn}})
            if (!(value >= 0))
                throw ValueError(std::string(name) + " must be >= 0, got " + formatNumber(value));
        if (opt.diffScale && !(*opt.diffScale > 0 && std::isfinite(*opt.diffScale)))
            throw ValueError("--diff-scale must be a positive number, got " + formatNumber(*opt.diffScale));
        return runComparisons(opt);
    } catch (const IncomparableError& e) {
        std::cerr << "hamilton: " << e.what() << "\n";
        return 3;
    } catch (const Error& e) {
        std::cerr << "hamilton: diff: " << e.what() << "\n";
        return 3;
    }
}

} // namespace hamilton::cli
