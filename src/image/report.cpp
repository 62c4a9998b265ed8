#include "image/report.h"

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/format.h"
#include "hamilton/version.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace hamilton::image {

namespace {

std::string jsonString(const std::string& s)
{
    std::string out = "\"";
    for (unsigned char c : s) {
        switch (c) {
        case '"': out += "\\\""; break;
        case '\\': out += "\\\\"; break;
        case '\n': out += "\\n"; break;
        case '\t': out += "\\t"; break;
        case '\r': out += "\\r"; break;
        default:
            if (c < 0x20) {
                char buf[8];
                std::snprintf(buf, sizeof buf, "\\u%04x", c);
                out += buf;
            } else {
                out += char(c);
            }
        }
    }
    return out + "\"";
}

std::string jsonNumber(double v)
{
    return std::isfinite(v) ? formatNumber(v) : "\"" + formatNumber(v) + "\"";
}

std::string escapeHtml(const std::string& s)
{
    std::string out;
    for (char c : s) {
        switch (c) {
        case '&': out += "&amp;"; break;
        case '<': out += "&lt;"; break;
        case '>': out += "&gt;"; break;
        case '"': out += "&quot;"; break;
        default: out += c;
        }
    }
    return out;
}

/// A number for the HTML table: six significant digits.
std::string short6(double v) { return formatNumber(v, 6); }

void statsJson(std::ostream& os, const ErrorStats& s)
{
    os << "{\"name\": " << jsonString(s.name) << ", \"channels\": [";
    for (size_t i = 0; i < s.channels.size(); ++i) os << (i ? ", " : "") << jsonString(s.channels[i]);
    os << "], \"mean\": " << jsonNumber(s.mean) << ", \"rms\": " << jsonNumber(s.rms)
       << ", \"max\": " << jsonNumber(s.max) << ", \"max_x\": " << s.maxX << ", \"max_y\": " << s.maxY
       << ", \"max_channel\": " << jsonString(s.maxChannel) << ", \"psnr\": " << jsonNumber(s.psnr)
       << ", \"warn_pixels\": " << s.warnPixels << ", \"warn_percent\": " << jsonNumber(s.warnPercent)
       << ", \"fail_pixels\": " << s.failPixels << ", \"fail_percent\": " << jsonNumber(s.failPercent);
    // Where the summary row's mean, RMS and PSNR cover other values than its channels
    // (compare.h): which channels, and how many background values were left out.
    if (s.averaged != s.channels || s.backgroundValues > 0) {
        os << ", \"averaged\": [";
        for (size_t i = 0; i < s.averaged.size(); ++i) os << (i ? ", " : "") << jsonString(s.averaged[i]);
        os << "], \"background_values\": " << s.backgroundValues;
    }
    os << "}";
}

void statsRow(std::ostream& os, const ErrorStats& s, const char* cls)
{
    os << "<tr class=\"" << cls << "\"><th>" << escapeHtml(s.name) << "</th><td>" << short6(s.mean)
       << "</td><td>" << short6(s.rms) << "</td><td>" << short6(s.max) << "</td><td>";
    if (s.maxX >= 0) os << "(" << s.maxX << ", " << s.maxY << ") " << escapeHtml(s.maxChannel);
    os << "</td><td>" << short6(s.psnr) << "</td><td>" << s.warnPixels << " (" << short6(s.warnPercent)
       << "%)</td><td>" << s.failPixels << " (" << short6(s.failPercent) << "%)</td></tr>\n";
}

} // namespace

FrameResult compareFramePair(const FramePair& pair, const CompareOptions& options, std::optional<double> diffScale,
                             std::optional<FloatImage>& a, std::optional<FloatImage>& b)
{
    FrameResult r;
    r.frame = pair.frame;
    r.pathA = pair.a;
    r.pathB = pair.b;
    if (!pair.missing.empty()) {
        r.error = pair.missing;
        return r;
    }
    try {
        // The headers first: two sizes that differ cannot be compared, which is said
        // before a pixel is read (a file of a few bytes may declare gigabytes of them).
        const ImageSize sizeA = readImageSize(pair.a), sizeB = readImageSize(pair.b);
        checkSameSize(sizeA.width, sizeA.height, sizeB.width, sizeB.height, pair.a, pair.b);
        a = readImage(pair.a);
        b = readImage(pair.b);
        r.comparison = compareImages(*a, *b, options, pair.a, pair.b);
        r.heatScales = diffScale ? std::vector<double>(r.comparison->layers.size(), *diffScale)
                                 : heatScales(*r.comparison);
    } catch (const IncomparableError& e) {
        r.error = e.reason();
    } catch (const IoError& e) {
        r.error = e.what();
    }
    return r;
}

Summary summarize(const std::vector<FrameResult>& results)
{
    Summary s;
    for (const FrameResult& r : results) {
        ++s.frames;
        switch (r.exitCode()) {
        case 0: ++s.pass; break;
        case 1: ++s.warn; break;
        case 2: ++s.fail; break;
        default: ++s.error; break;
        }
        s.exitCode = std::max(s.exitCode, r.exitCode());
        if (r.comparison && r.comparison->all.max > s.largestError) {
            s.largestError = r.comparison->all.max;
            s.largestErrorFrame = r.frame.value_or(0);
        }
    }
    return s;
}

const char* Summary::verdict() const
{
    return exitCode == 0 ? "PASS" : exitCode == 1 ? "WARN" : exitCode == 2 ? "FAIL" : "ERROR";
}

Report::Report(const std::string& inputA, const std::string& inputB, const Thresholds& thresholds,
               bool embedImages, int maxImageWidth, const std::string& imageDir)
    : mInputA(inputA), mInputB(inputB), mThresholds(thresholds), mEmbedImages(embedImages),
      mMaxImageWidth(maxImageWidth), mImageDir(imageDir)
{
}

std::string Report::fullSizeImageName(size_t index, const std::string& what)
{
    std::string name = "images/f" + std::to_string(index) + "." + what + ".png";
    for (char& c : name)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-' && c != '_' && c != '/') c = '_';
    return name;
}

void Report::add(const FrameResult& result, const FloatImage* a, const FloatImage* b)
{
    const size_t index = mResults.size();
    mResults.push_back(result);
    Pictures p;
    if (!mEmbedImages && mImageDir.empty()) {
        mPictures.push_back(std::move(p));
        return;
    }
    // Each picture once at full size: embedded shrunk, and written as it is.
    auto keep = [&](const FloatImage& image, const std::string& what, int width, std::string* embedded) {
        if (mEmbedImages) *embedded = base64Encode(encodePng(shrinkToWidth(image, width)));
        if (!mImageDir.empty()) writeImage(image, mImageDir + "/" + fullSizeImageName(index, what));
    };
    if (a) keep(displayImage(*a), "A", mMaxImageWidth, &p.a);
    if (b) keep(displayImage(*b), "B", mMaxImageWidth, &p.b);
    if (const std::optional<Comparison>& c = result.comparison) {
        keep(heatMap(*c, result.heatScales), "diff", mMaxImageWidth, &p.heat);
        if (c->layers.size() > 1) {
            p.layers.resize(c->layers.size());
            for (size_t l = 0; l < c->layers.size(); ++l)
                keep(layerHeatMap(*c, l, result.heatScales[l]), "diff." + c->layers[l].name,
                     std::max(1, mMaxImageWidth / 3), &p.layers[l]);
        }
    }
    p.fullSize = !mImageDir.empty();
    mPictures.push_back(std::move(p));
}

std::string Report::json() const
{
    const Thresholds& t = mThresholds;
    std::ostringstream os;
    os << "{\n  \"tool\": \"hamilton diff\",\n  \"version\": " << jsonString(kVersion)
       << ",\n  \"a\": " << jsonString(mInputA) << ",\n  \"b\": " << jsonString(mInputB)
       << ",\n  \"thresholds\": {\"fail\": " << jsonNumber(t.fail)
       << ", \"failpercent\": " << jsonNumber(t.failPercent) << ", \"hardfail\": " << jsonNumber(t.hardFail)
       << ", \"warn\": " << jsonNumber(t.warn) << ", \"warnpercent\": " << jsonNumber(t.warnPercent)
       << ", \"hardwarn\": " << jsonNumber(t.hardWarn) << "},\n  \"frames\": [";
    for (size_t i = 0; i < mResults.size(); ++i) {
        const FrameResult& r = mResults[i];
        os << (i ? "," : "") << "\n    {\"frame\": " << (r.frame ? std::to_string(*r.frame) : "null")
           << ", \"a\": " << jsonString(r.pathA) << ", \"b\": " << jsonString(r.pathB)
           << ", \"status\": " << jsonString(r.status()) << ", \"exit_code\": " << r.exitCode();
        if (!r.comparison) {
            os << ", \"error\": " << jsonString("cannot compare: " + r.error) << "}";
            continue;
        }
        const Comparison& c = *r.comparison;
        os << ", \"reason\": " << jsonString(c.reason) << ",\n     \"width\": " << c.width
           << ", \"height\": " << c.height << ", \"pixels\": " << c.pixelCount()
           << ", \"ssim\": " << (std::isfinite(c.ssim) ? formatNumber(c.ssim) : std::string("null"))
           << ",\n     \"heat_scales\": {";
        for (size_t l = 0; l < c.layers.size() && l < r.heatScales.size(); ++l)
            os << (l ? ", " : "") << jsonString(c.layers[l].name) << ": " << jsonNumber(r.heatScales[l]);
        os << "},\n     \"overall\": ";
        statsJson(os, c.all);
        os << ",\n     \"layers\": [";
        for (size_t l = 0; l < c.layers.size(); ++l) {
            os << (l ? ",\n       " : "\n       ");
            statsJson(os, c.layers[l]);
        }
        os << "],\n     \"channels\": [";
        for (size_t k = 0; k < c.channels.size(); ++k) {
            os << (k ? ",\n       " : "\n       ");
            statsJson(os, c.channels[k]);
        }
        os << "]}";
    }
    const Summary s = summarize(mResults);
    os << "\n  ],\n  \"summary\": {\"frames\": " << s.frames << ", \"pass\": " << s.pass
       << ", \"warn\": " << s.warn << ", \"fail\": " << s.fail << ", \"error\": " << s.error
       << ", \"exit_code\": " << s.exitCode << "}\n}\n";
    return os.str();
}

namespace {

/// The overall status of a summary, as the page names it.
const char* overallStatus(const Summary& s)
{
    return s.exitCode == 0 ? "PASS" : s.exitCode == 1 ? "WARN" : s.exitCode == 2 ? "FAIL" : "ERROR";
}

/// The page's head (title and style sheet) and its heading, both naming the overall
/// status.
void writeHead(std::ostream& os, const char* overall)
{
    os << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
          "<title>hamilton diff: " << overall << "</title>\n<style>\n"
          "body { font-family: sans-serif; margin: 16px; background: #f4f4f4; color: #222; }\n"
          "section { background: #fff; margin: 12px 0; padding: 8px 12px; border-left: 8px solid #999; }\n"
          ".PASS { border-color: #2a2; } .WARN { border-color: #e90; } .FAIL { border-color: #d22; }\n"
          ".ERROR { border-color: #808; }\n"
          "table.index tr.PASS td { color: #171; } table.index tr.FAIL td, table.index tr.ERROR td { color: #b11; }\n"
          "table.index tr.WARN td { color: #a60; }\n"
          ".images { display: grid; grid-template-columns: repeat(4, 1fr); gap: 8px; }\n"
          ".layers { display: grid; grid-template-columns: repeat(6, 1fr); gap: 8px; margin-top: 8px; }\n"
          "figure { margin: 0; } figure img { width: 100%; image-rendering: pixelated; display: block; }\n"
          "figure.ab img { cursor: pointer; }\n"
          "figcaption { font-size: 12px; word-break: break-all; }\n"
          "table { border-collapse: collapse; font-size: 13px; margin-top: 8px; }\n"
          "td, th { border: 1px solid #ccc; padding: 2px 6px; text-align: right; }\n"
          "tr.layer th, tr.layer td { background: #eef; } tr.all th, tr.all td { font-weight: bold; }\n"
          "</style>\n</head>\n<body>\n<h1>hamilton diff: " << overall << "</h1>\n";
}

/// The inputs, the thresholds and the count of comparisons by status.
void writeInputs(std::ostream& os, const std::string& inputA, const std::string& inputB, const Thresholds& t,
                 const Summary& s)
{
    os << "<p>A: <code>" << escapeHtml(inputA) << "</code><br>B: <code>" << escapeHtml(inputB)
       << "</code><br>thresholds: fail " << short6(t.fail) << ", failpercent " << short6(t.failPercent)
       << ", hardfail " << short6(t.hardFail) << ", warn " << short6(t.warn) << ", warnpercent "
       << short6(t.warnPercent) << ", hardwarn " << short6(t.hardWarn) << "</p>\n<p>" << s.frames
       << (s.frames == 1 ? " comparison: " : " comparisons: ") << s.pass << " pass, " << s.warn << " warn, "
       << s.fail << " fail, " << s.error << " cannot compare</p>\n";
}

/// An index of the frames, each linking to its section (pages of several frames).
void writeFrameIndex(std::ostream& os, const std::vector<FrameResult>& results)
{
    os << "<table class=\"index\">\n<tr><th>frame</th><th>status</th><th>max</th><th>RMS</th>"
          "<th>&gt; fail</th><th>SSIM</th></tr>\n";
    for (size_t i = 0; i < results.size(); ++i) {
        const FrameResult& r = results[i];
        os << "<tr class=\"" << r.status() << "\"><th><a href=\"#f" << i << "\">"
           << (r.frame ? std::to_string(*r.frame) : std::to_string(i + 1)) << "</a></th><td>" << r.status()
           << "</td>";
        if (r.comparison)
            os << "<td>" << short6(r.comparison->all.max) << "</td><td>" << short6(r.comparison->all.rms)
               << "</td><td>" << short6(r.comparison->all.failPercent) << "%</td><td>"
               << ssimText(r.comparison->ssim) << "</td></tr>\n";
        else
            os << "<td colspan=\"4\">" << escapeHtml(r.error) << "</td></tr>\n";
    }
    os << "</table>\n";
}

/// The pictures of one frame's section (Report::Pictures, seen from here).
struct SectionPictures {
    const std::string& a;
    const std::string& b;
    const std::string& heat;
    const std::vector<std::string>& layers;
    bool fullSize;
};

/// A picture of frame `index`, linked to its full-size file when there is one.
void writeFigure(std::ostream& os, size_t index, bool fullSize, const std::string& data, const std::string& what,
                 const std::string& caption, const char* id)
{
    os << "<figure>";
    if (fullSize) os << "<a href=\"" << Report::fullSizeImageName(index, what) << "\">";
    if (!data.empty())
        os << "<img" << id << " alt=\"" << escapeHtml(caption) << "\" src=\"data:image/png;base64," << data
           << "\">";
    if (fullSize) os << "</a>";
    os << "<figcaption>" << escapeHtml(caption) << "</figcaption></figure>\n";
}

/// The A/B toggle of frame `index`: it shows A's and B's pictures (copied there by the
/// script at the end of the page).
void writeAbToggle(std::ostream& os, size_t index, bool fullSize)
{
    os << "<figure class=\"ab\" data-frame=\"f" << index << "\" data-show=\"A\"><img alt=\"A/B toggle\">"
       << "<figcaption>A/B toggle: click or press space to flip (A, B: show one); showing <b>A</b>";
    if (fullSize)
        os << "; full size: <a href=\"" << Report::fullSizeImageName(index, "A") << "\">A</a>, <a href=\""
           << Report::fullSizeImageName(index, "B") << "\">B</a>";
    os << "</figcaption></figure>\n";
}

/// The pictures of a compared frame: the A/B toggle, A, B and the combined heat map,
/// then the per-layer heat maps when there are several layers.
void writeFramePictures(std::ostream& os, size_t index, const FrameResult& r, const SectionPictures& p)
{
    const Comparison& c = *r.comparison;
    os << "<div class=\"images\">\n";
    const std::string idA = " id=\"f" + std::to_string(index) + "-A\"",
                      idB = " id=\"f" + std::to_string(index) + "-B\"";
    if (!p.a.empty() && !p.b.empty()) writeAbToggle(os, index, p.fullSize);
    writeFigure(os, index, p.fullSize, p.a, "A", "A: " + r.pathA, idA.c_str());
    writeFigure(os, index, p.fullSize, p.b, "B", "B: " + r.pathB, idB.c_str());
    std::string scales;
    for (size_t l = 0; l < c.layers.size() && l < r.heatScales.size(); ++l)
        scales += (l ? ", " : "") + c.layers[l].name + " " + short6(r.heatScales[l]);
    writeFigure(os, index, p.fullSize, p.heat, "diff", "difference: black 0, bright at " + scales, "");
    os << "</div>\n";
    if (!p.layers.empty()) {
        os << "<div class=\"layers\">\n";
        for (size_t l = 0; l < p.layers.size(); ++l)
            writeFigure(os, index, p.fullSize, p.layers[l], "diff." + c.layers[l].name,
                        c.layers[l].name + ": black 0, bright " + short6(r.heatScales[l]), "");
        os << "</div>\n";
    }
}

/// The error statistics of a compared frame: per channel, per layer, all together.
void writeStatsTable(std::ostream& os, const Comparison& c)
{
    os << "<table>\n<tr><th></th><th>mean</th><th>RMS</th><th>max</th><th>at</th>"
          "<th>PSNR dB</th><th>&gt; warn</th><th>&gt; fail</th></tr>\n";
    for (const ErrorStats& ch : c.channels) statsRow(os, ch, "channel");
    for (const ErrorStats& l : c.layers) statsRow(os, l, "layer");
    statsRow(os, c.all, "all");
    os << "</table>\n";
}

/// The section of frame `index`: its status, and the reason it cannot be compared, or
/// the comparison's reason, size, SSIM, pictures and statistics.
void writeFrameSection(std::ostream& os, size_t index, const FrameResult& r, const SectionPictures& p)
{
    os << "<section id=\"f" << index << "\" class=\"" << r.status() << "\">\n<h2>"
       << (r.frame ? "frame " + std::to_string(*r.frame) + ": " : std::string()) << r.status() << "</h2>\n";
    if (!r.comparison) {
        os << "<p>cannot compare: " << escapeHtml(r.error) << "</p>\n</section>\n";
        return;
    }
    const Comparison& c = *r.comparison;
    os << "<p>" << escapeHtml(c.reason) << "<br>" << c.width << "x" << c.height << ", SSIM " << ssimText(c.ssim)
       << "</p>\n";
    writeFramePictures(os, index, r, p);
    writeStatsTable(os, c);
    os << "</section>\n";
}

/// The A/B toggles: a click flips one, space flips all, A and B show one side.
void writeToggleScript(std::ostream& os)
{
    os << "<script>\n"
          "function show(f, side) {\n"
          "  const img = document.getElementById(f.dataset.frame + '-' + side);\n"
          "  if (!img) return;\n"
          "  f.dataset.show = side;\n"
          "  f.querySelector('img').src = img.src;\n"
          "  f.querySelector('b').textContent = side;\n"
          "}\n"
          "const toggles = document.querySelectorAll('figure.ab');\n"
          "const other = f => f.dataset.show === 'A' ? 'B' : 'A';\n"
          "toggles.forEach(f => { show(f, 'A'); f.querySelector('img').addEventListener('click', () => show(f, other(f))); });\n"
          "document.addEventListener('keydown', e => {\n"
          "  if (e.ctrlKey || e.metaKey || e.altKey) return;\n"
          "  const k = e.key.toUpperCase();\n"
          "  if (k === ' ') { e.preventDefault(); toggles.forEach(f => show(f, other(f))); }\n"
          "  else if (k === 'A' || k === 'B') toggles.forEach(f => show(f, k));\n"
          "});\n"
          "</script>\n";
}

} // namespace

std::string Report::html() const
{
    const Summary s = summarize(mResults);
    std::ostringstream os;
    writeHead(os, overallStatus(s));
    writeInputs(os, mInputA, mInputB, mThresholds, s);
    if (mResults.size() > 1) writeFrameIndex(os, mResults);
    for (size_t i = 0; i < mResults.size(); ++i) {
        const Pictures& p = mPictures[i];
        writeFrameSection(os, i, mResults[i], SectionPictures{p.a, p.b, p.heat, p.layers, p.fullSize});
    }
    writeToggleScript(os);
    os << "</body>\n</html>\n";
    return os.str();
}

void Report::write(const std::string& dir) const
{
    createDirectories(dir);
    writeTextFile(dir + "/report.json", json(), OutputKind::Json);
    writeTextFile(dir + "/index.html", html(), OutputKind::Html);
}

} // namespace hamilton::image
