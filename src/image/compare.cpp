#include "image/compare.h"

#include "image/oiio_door.h"

#include "util/format.h"
#include "util/parallel.h"
#include "util/printable.h"


#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <sstream>

namespace hamilton::image {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string joined(const std::vector<std::string>& items)
{
    std::string s;
    for (size_t i = 0; i < items.size(); ++i) s += (i ? "," : "") + items[i];
    return s;
}

/// Running error statistics of one channel over some rows.
struct ChannelAccumulator {
    double sum = 0, sumSquares = 0, max = 0;
    int maxX = -1, maxY = -1;
    std::size_t warnCount = 0, failCount = 0;
    /// The same sums over the values without a background difference, and how many
    /// values had one (e > 0 with a background value on a side).
    double foregroundSum = 0, foregroundSumSquares = 0;
    std::size_t backgroundCount = 0;
};

/// The results of one row, or of all rows once reduced (in row order, so that sums
/// do not depend on threads).
struct RowAccumulator {
    std::vector<ChannelAccumulator> channels;
    std::vector<std::size_t> layerWarn, layerFail;
    std::size_t warn = 0, fail = 0;
};

/// The channels of `image` that `request` selects (a channel or a layer name).
std::vector<std::string> selectChannels(const FloatImage& image, const std::string& request)
{
    if (image.channelIndex(request) >= 0) return {request};
    std::vector<std::string> out;
    for (const std::string& c : image.channels)
        if (layerOf(c) == request) out.push_back(c);
    return out;
}

/// Every channel, in A's order, when both images have the same channel set.
std::vector<std::string> allChannels(const FloatImage& a, const FloatImage& b, const std::string& nameA,
                                     const std::string& nameB)
{
    std::vector<std::string> onlyA, onlyB;
    for (const std::string& c : a.channels)
        if (b.channelIndex(c) < 0) onlyA.push_back(c);
    for (const std::string& c : b.channels)
        if (a.channelIndex(c) < 0) onlyB.push_back(c);
    if (!onlyA.empty() || !onlyB.empty()) {
        std::string msg = "channels differ:";
        if (!onlyA.empty()) msg += " only in " + printable(nameA) + ": " + joined(onlyA);
        if (!onlyA.empty() && !onlyB.empty()) msg += ";";
        if (!onlyB.empty()) msg += " only in " + printable(nameB) + ": " + joined(onlyB);
        throw IncomparableError(msg);
    }
    return a.channels;
}

/// The channels that `requests` (channel or layer names) select, in A's order;
/// each must be in both images.
std::vector<std::string> requestedChannels(const FloatImage& a, const FloatImage& b,
                                           const std::vector<std::string>& requests,
                                           const std::string& nameA, const std::string& nameB)
{
    std::set<std::string> wanted;
    for (const std::string& request : requests) {
        const std::vector<std::string> inA = selectChannels(a, request);
        if (inA.empty()) throw IncomparableError("channel " + request + " is not in " + printable(nameA));
        if (selectChannels(b, request).empty())
            throw IncomparableError("channel " + request + " is not in " + printable(nameB));
        wanted.insert(inA.begin(), inA.end());
    }
    std::vector<std::string> names;
    for (const std::string& c : a.channels)
        if (wanted.count(c)) {
            if (b.channelIndex(c) < 0) throw IncomparableError("channel " + c + " is not in " + printable(nameB));
            names.push_back(c);
        }
    return names;
}

/// The compared channels, where they are in both images, and their layers.
struct ChannelPlan {
    std::vector<std::string> names;       ///< in A's order
    std::vector<int> indexA, indexB;      ///< per compared channel
    std::vector<int> layerIndex;          ///< per compared channel, into layerNames
    std::vector<std::string> layerNames;  ///< in order of first channel

    int channelCount() const { return int(names.size()); }
    int layerCount() const { return int(layerNames.size()); }
};

/// The plan for comparing channels `names` of `a` and `b`.
ChannelPlan planChannels(const FloatImage& a, const FloatImage& b, std::vector<std::string> names)
{
    ChannelPlan plan;
    plan.names = std::move(names);
    for (const std::string& name : plan.names) {
        plan.indexA.push_back(a.channelIndex(name));
        plan.indexB.push_back(b.channelIndex(name));
        const std::string layer = layerOf(name);
        auto it = std::find(plan.layerNames.begin(), plan.layerNames.end(), layer);
        plan.layerIndex.push_back(int(it - plan.layerNames.begin()));
        if (it == plan.layerNames.end()) plan.layerNames.push_back(layer);
    }
    return plan;
}

/// The error statistics of row `y`; writes the row's part of `errorMap` (the
/// largest error of each pixel) and of each layer's map. `layerWarned`,
/// `layerFailed` and `layerMax` are scratch space of one entry per layer.
void accumulateRow(const FloatImage& a, const FloatImage& b, const ChannelPlan& plan, const Thresholds& t,
                   int y, RowAccumulator& row, std::vector<float>& errorMap,
                   std::vector<std::vector<float>>& layerMaps, std::vector<char>& layerWarned,
                   std::vector<char>& layerFailed, std::vector<double>& layerMax)
{
    const int nch = plan.channelCount(), nlayers = plan.layerCount();
    row.channels.assign(size_t(nch), {});
    row.layerWarn.assign(size_t(nlayers), 0);
    row.layerFail.assign(size_t(nlayers), 0);
    for (int x = 0; x < a.width; ++x) {
        std::fill(layerWarned.begin(), layerWarned.end(), 0);
        std::fill(layerFailed.begin(), layerFailed.end(), 0);
        std::fill(layerMax.begin(), layerMax.end(), 0.0);
        double pixelMax = 0;
        for (int c = 0; c < nch; ++c) {
            const float va = a.at(x, y, plan.indexA[size_t(c)]), vb = b.at(x, y, plan.indexB[size_t(c)]);
            const double e = valueError(va, vb);
            double& shown = layerMax[size_t(plan.layerIndex[size_t(c)])];
            const bool background = e > 0 && (isBackgroundValue(va) || isBackgroundValue(vb));
            shown = std::max(shown, background ? kInf : e);
            ChannelAccumulator& acc = row.channels[size_t(c)];
            acc.sum += e;
            acc.sumSquares += e * e;
            if (background) {
                ++acc.backgroundCount;
            } else {
                acc.foregroundSum += e;
                acc.foregroundSumSquares += e * e;
            }
            if (e > acc.max) {
                acc.max = e;
                acc.maxX = x;
                acc.maxY = y;
            }
            if (e > t.warn) {
                ++acc.warnCount;
                layerWarned[size_t(plan.layerIndex[size_t(c)])] = 1;
            }
            if (e > t.fail) {
                ++acc.failCount;
                layerFailed[size_t(plan.layerIndex[size_t(c)])] = 1;
            }
            pixelMax = std::max(pixelMax, e);
        }
        bool warned = false, failed = false;
        for (int l = 0; l < nlayers; ++l) {
            row.layerWarn[size_t(l)] += layerWarned[size_t(l)];
            row.layerFail[size_t(l)] += layerFailed[size_t(l)];
            warned = warned || layerWarned[size_t(l)];
            failed = failed || layerFailed[size_t(l)];
        }
        row.warn += warned;
        row.fail += failed;
        const size_t pixel = size_t(y) * size_t(a.width) + size_t(x);
        errorMap[pixel] = float(pixelMax);
        for (int l = 0; l < nlayers; ++l) layerMaps[size_t(l)][pixel] = float(layerMax[size_t(l)]);
    }
}

/// Every row's statistics, rows in parallel; fills `errorMap` and `layerMaps`
/// (width × height each).
std::vector<RowAccumulator> accumulateRows(const FloatImage& a, const FloatImage& b, const ChannelPlan& plan,
                                           const Thresholds& t, std::vector<float>& errorMap,
                                           std::vector<std::vector<float>>& layerMaps)
{
    std::vector<RowAccumulator> rows(size_t(a.height));
    const size_t nlayers = size_t(plan.layerCount());
    tbb::parallel_for(tbb::blocked_range<int>(0, a.height), [&](const tbb::blocked_range<int>& r) {
        std::vector<char> layerWarned(nlayers), layerFailed(nlayers);
        std::vector<double> layerMax(nlayers);
        for (int y = r.begin(); y != r.end(); ++y)
            accumulateRow(a, b, plan, t, y, rows[size_t(y)], errorMap, layerMaps, layerWarned, layerFailed,
                          layerMax);
    });
    return rows;
}

/// The rows reduced in row order (so that sums do not depend on threads): one
/// accumulator per channel, warning and failing pixel counts per layer and overall.
RowAccumulator reduceRows(const std::vector<RowAccumulator>& rows, const ChannelPlan& plan)
{
    const int nch = plan.channelCount(), nlayers = plan.layerCount();
    RowAccumulator total;
    total.channels.assign(size_t(nch), {});
    total.layerWarn.assign(size_t(nlayers), 0);
    total.layerFail.assign(size_t(nlayers), 0);
    for (const RowAccumulator& row : rows) {
        for (int c = 0; c < nch; ++c) {
            const ChannelAccumulator& r = row.channels[size_t(c)];
            ChannelAccumulator& acc = total.channels[size_t(c)];
            acc.sum += r.sum;
            acc.sumSquares += r.sumSquares;
            if (r.max > acc.max) {
                acc.max = r.max;
                acc.maxX = r.maxX;
                acc.maxY = r.maxY;
            }
            acc.warnCount += r.warnCount;
            acc.failCount += r.failCount;
            acc.foregroundSum += r.foregroundSum;
            acc.foregroundSumSquares += r.foregroundSumSquares;
            acc.backgroundCount += r.backgroundCount;
        }
        for (int l = 0; l < nlayers; ++l) {
            total.layerWarn[size_t(l)] += row.layerWarn[size_t(l)];
            total.layerFail[size_t(l)] += row.layerFail[size_t(l)];
        }
        total.warn += row.warn;
        total.fail += row.fail;
    }
    return total;
}

/// How the mean, RMS and PSNR of a row are taken.
enum class Averages {
    Members,    ///< over its channels, every value
    Color,      ///< over its colour channels (isColorChannel) only
    Foreground, ///< over its channels, leaving out the values with a background difference
};

/// The statistics over the compared channels `members` (indices into plan.names)
/// of an image of `pixels` pixels; mean, RMS and PSNR as `averages` says.
ErrorStats statsOf(const std::string& name, const std::vector<int>& members, std::size_t warnPixels,
                   std::size_t failPixels, const RowAccumulator& total, const ChannelPlan& plan, double pixels,
                   Averages averages = Averages::Members)
{
    ErrorStats s;
    s.name = name;
    double sum = 0, sumSquares = 0, count = 0;
    for (int c : members) {
        const ChannelAccumulator& acc = total.channels[size_t(c)];
        s.channels.push_back(plan.names[size_t(c)]);
        if (averages != Averages::Color || isColorChannel(plan.names[size_t(c)])) {
            s.averaged.push_back(plan.names[size_t(c)]);
            const bool foreground = averages == Averages::Foreground;
            sum += foreground ? acc.foregroundSum : acc.sum;
            sumSquares += foreground ? acc.foregroundSumSquares : acc.sumSquares;
            count += pixels - (foreground ? double(acc.backgroundCount) : 0.0);
            if (foreground) s.backgroundValues += acc.backgroundCount;
        }
        // The largest error; ties go to the earlier pixel in scan order.
        const bool better = acc.max > s.max ||
                            (acc.max == s.max && acc.maxY >= 0 &&
                             (s.maxY < 0 || acc.maxY < s.maxY || (acc.maxY == s.maxY && acc.maxX < s.maxX)));
        if (better) {
            s.max = acc.max;
            s.maxX = acc.maxX;
            s.maxY = acc.maxY;
            s.maxChannel = plan.names[size_t(c)];
        }
    }
    s.mean = count > 0 ? sum / count : 0.0;
    const double mse = count > 0 ? sumSquares / count : 0.0;
    s.rms = std::sqrt(mse);
    s.psnr = mse > 0 ? 10.0 * std::log10(1.0 / mse) : kInf;
    s.warnPixels = warnPixels;
    s.failPixels = failPixels;
    s.warnPercent = 100.0 * double(warnPixels) / pixels;
    s.failPercent = 100.0 * double(failPixels) / pixels;
    return s;
}

/// Fills result.channels, result.layers and result.all from the reduced rows.
void setStatistics(Comparison& result, const RowAccumulator& total, const ChannelPlan& plan)
{
    const double n = double(result.pixelCount());
    std::vector<int> allMembers;
    for (int c = 0; c < plan.channelCount(); ++c) {
        const ChannelAccumulator& acc = total.channels[size_t(c)];
        result.channels.push_back(
            statsOf(plan.names[size_t(c)], {c}, acc.warnCount, acc.failCount, total, plan, n));
        allMembers.push_back(c);
    }
    for (int l = 0; l < plan.layerCount(); ++l) {
        std::vector<int> members;
        for (int c = 0; c < plan.channelCount(); ++c)
            if (plan.layerIndex[size_t(c)] == l) members.push_back(c);
        result.layers.push_back(statsOf(plan.layerNames[size_t(l)], members, total.layerWarn[size_t(l)],
                                        total.layerFail[size_t(l)], total, plan, n));
    }
    // The summary row's averages: over the colour channels when any is compared (the
    // values a PSNR of peak 1 is meant for), else over every channel without the
    // background differences (a silhouette against the far depth, 3.4e38 apart).
    const bool anyColor = std::any_of(plan.names.begin(), plan.names.end(), isColorChannel);
    result.all = statsOf("all", allMembers, total.warn, total.fail, total, plan, n,
                         anyColor ? Averages::Color : Averages::Foreground);
}

/// Sets result.verdict and result.reason from result.all, as idiff decides (but
/// returning WARN whenever it applies).
void decideVerdict(Comparison& result, const Thresholds& t)
{
    const ErrorStats& all = result.all;
    const double n = double(result.pixelCount());
    auto num = [](double v) { return formatNumber(v, 6); };
    auto where = [&] {
        return " at (" + std::to_string(all.maxX) + "," + std::to_string(all.maxY) + ") in " + all.maxChannel;
    };
    auto over = [&](std::size_t pixels, double percent, const char* flag, double threshold,
                    const char* percentFlag, double limit) {
        return std::to_string(pixels) + " pixels (" + num(percent) + "%) over " + flag + " " + num(threshold) +
               ", more than " + percentFlag + " " + num(limit);
    };
    if (double(all.failPixels) * 100.0 > t.failPercent * n) {
        result.verdict = Verdict::Fail;
        result.reason = over(all.failPixels, all.failPercent, "--fail", t.fail, "--failpercent", t.failPercent);
    } else if (all.max > t.hardFail) {
        result.verdict = Verdict::Fail;
        result.reason = "max error " + num(all.max) + where() + " over --hardfail " + num(t.hardFail);
    } else if (double(all.warnPixels) * 100.0 > t.warnPercent * n) {
        result.verdict = Verdict::Warn;
        result.reason = over(all.warnPixels, all.warnPercent, "--warn", t.warn, "--warnpercent", t.warnPercent);
    } else if (all.max > t.hardWarn) {
        result.verdict = Verdict::Warn;
        result.reason = "max error " + num(all.max) + where() + " over --hardwarn " + num(t.hardWarn);
    } else {
        result.verdict = Verdict::Pass;
        result.reason = "max error " + num(all.max) + (all.max > 0 ? where() : std::string()) + ", " +
                        std::to_string(all.warnPixels) + " pixels over --warn " + num(t.warn) + ", " +
                        std::to_string(all.failPixels) + " over --fail " + num(t.fail);
    }
}

/// Mean SSIM of luminance when asked for, R, G and B or Y are compared, and the
/// images are 11×11 or larger; else NaN.
double ssimIfApplicable(const FloatImage& a, const FloatImage& b, const std::vector<std::string>& names,
                        bool wanted)
{
    if (!wanted || a.width < 11 || a.height < 11) return std::numeric_limits<double>::quiet_NaN();
    auto has = [&](const char* c) { return std::count(names.begin(), names.end(), c) > 0; };
    if (!(has("R") && has("G") && has("B")) && !has("Y")) return std::numeric_limits<double>::quiet_NaN();
    return meanSsim(ssimLuminance(a), ssimLuminance(b), a.width, a.height);
}
/// Mean SSIM over the rows of the valid region, in row order.
double ssimFromMoments(const std::array<std::vector<double>, 5>& h, int outWidth, int height,
                       const std::array<double, 11>& g)
{
    constexpr double C1 = 0.01 * 0.01, C2 = 0.03 * 0.03;
    const int outHeight = height - 10;
    std::vector<double> rowSums(static_cast<size_t>(outHeight), 0.0);
    tbb::parallel_for(tbb::blocked_range<int>(0, outHeight), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y != r.end(); ++y) {
            double rowSum = 0;
            for (int x = 0; x < outWidth; ++x) {
                double m[5] = {0, 0, 0, 0, 0};
                for (int k = 0; k < 11; ++k)
                    for (int s = 0; s < 5; ++s) m[s] += g[k] * h[s][size_t(y + k) * outWidth + x];
                const double mx = m[0], my = m[1];
                const double vx = m[2] - mx * mx, vy = m[3] - my * my, cxy = m[4] - mx * my;
                rowSum += ((2 * mx * my + C1) * (2 * cxy + C2)) /
                          ((mx * mx + my * my + C1) * (vx + vy + C2));
            }
            rowSums[size_t(y)] = rowSum;
        }
    });
    double total = 0;
    for (double s : rowSums) total += s;
    return total / (double(outWidth) * double(outHeight));
}

} // namespace

std::ostream& operator<<(std::ostream& os, const Thresholds& t)
{
    return os << "fail " << t.fail << " failpercent " << t.failPercent << " hardfail " << t.hardFail
              << " warn " << t.warn << " warnpercent " << t.warnPercent << " hardwarn " << t.hardWarn;
}

const char* verdictName(Verdict v)
{
    switch (v) {
    case Verdict::Pass: return "PASS";
    case Verdict::Warn: return "WARN";
    case Verdict::Fail: return "FAIL";
    }
    return "?";
}

std::ostream& operator<<(std::ostream& os, Verdict v) { return os << verdictName(v); }

std::ostream& operator<<(std::ostream& os, const ErrorStats& s)
{
    return os << s.name << ": mean " << s.mean << " rms " << s.rms << " max " << s.max << " at ("
              << s.maxX << "," << s.maxY << ") " << s.maxChannel << " psnr " << s.psnr << " warn "
              << s.warnPixels << " (" << s.warnPercent << "%) fail " << s.failPixels << " ("
              << s.failPercent << "%)";
}

std::string layerOf(const std::string& channel)
{
    const size_t dot = channel.rfind('.');
    if (dot != std::string::npos) return channel.substr(0, dot);
    if (channel == "R" || channel == "G" || channel == "B" || channel == "A") return "RGBA";
    return channel;
}

bool isColorChannel(const std::string& channel)
{
    const std::string last = channel.substr(channel.rfind('.') == std::string::npos ? 0 : channel.rfind('.') + 1);
    return last == "R" || last == "G" || last == "B" || last == "A" || channel == "Y";
}

bool isBackgroundValue(float v) { return !std::isfinite(v) || std::abs(v) >= std::numeric_limits<float>::max(); }

double valueError(float a, float b)
{
    if (a == b) return 0.0;  // also equal infinities
    if (std::isnan(a) && std::isnan(b)) return 0.0;
    if (!std::isfinite(a) || !std::isfinite(b)) return kInf;
    return std::abs(double(a) - double(b));
}

Comparison compareImages(const FloatImage& a, const FloatImage& b, const CompareOptions& options,
                         const std::string& nameA, const std::string& nameB)
{
    checkSameSize(a.width, a.height, b.width, b.height, nameA, nameB);
    std::vector<std::string> names = options.channels.empty()
                                         ? allChannels(a, b, nameA, nameB)
                                         : requestedChannels(a, b, options.channels, nameA, nameB);
    if (names.empty()) throw IncomparableError(printable(nameA) + " has no channels");
    const ChannelPlan plan = planChannels(a, b, std::move(names));

    Comparison result;
    result.width = a.width;
    result.height = a.height;
    result.errorMap.assign(result.pixelCount(), 0.0f);
    result.layerErrorMaps.assign(size_t(plan.layerCount()), std::vector<float>(result.pixelCount(), 0.0f));
    const RowAccumulator total = reduceRows(
        accumulateRows(a, b, plan, options.thresholds, result.errorMap, result.layerErrorMaps), plan);
    setStatistics(result, total, plan);
    decideVerdict(result, options.thresholds);
    result.ssim = ssimIfApplicable(a, b, plan.names, options.ssim);
    return result;
}

std::vector<float> ssimLuminance(const FloatImage& image)
{
    const int r = image.channelIndex("R"), g = image.channelIndex("G"), b = image.channelIndex("B");
    const int yc = image.channelIndex("Y");
    if ((r < 0 || g < 0 || b < 0) && yc < 0)
        throw ValueError("SSIM needs channels R, G, B or Y");
    std::vector<float> out(image.pixelCount());
    auto unit = [](float v) { return std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : (v > 0 ? 1.0f : 0.0f); };
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            float v;
            if (r >= 0 && g >= 0 && b >= 0)
                v = 0.2126f * unit(image.at(x, y, r)) + 0.7152f * unit(image.at(x, y, g)) +
                    0.0722f * unit(image.at(x, y, b));
            else
                v = unit(image.at(x, y, yc));
            out[size_t(y) * image.width + x] = v;
        }
    return out;
}

double meanSsim(const std::vector<float>& x, const std::vector<float>& y, int width, int height)
{
    if (width < 11 || height < 11) return std::numeric_limits<double>::quiet_NaN();
    // The separable Gaussian window: 11 taps, sigma 1.5, normalised.
    std::array<double, 11> g{};
    double gsum = 0;
    for (int i = 0; i < 11; ++i) gsum += g[size_t(i)] = std::exp(-double((i - 5) * (i - 5)) / (2 * 1.5 * 1.5));
    for (double& w : g) w /= gsum;

    // Horizontal pass over the five moments x, y, x², y², xy ("valid" columns only).
    const int outWidth = width - 10;
    std::array<std::vector<double>, 5> h;
    for (auto& plane : h) plane.assign(size_t(outWidth) * height, 0.0);
    tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& r) {
        for (int row = r.begin(); row != r.end(); ++row)
            for (int col = 0; col < outWidth; ++col) {
                double m[5] = {0, 0, 0, 0, 0};
                for (int k = 0; k < 11; ++k) {
                    const size_t i = size_t(row) * width + col + k;
                    const double xv = x[i], yv = y[i];
                    m[0] += g[size_t(k)] * xv;
                    m[1] += g[size_t(k)] * yv;
                    m[2] += g[size_t(k)] * xv * xv;
                    m[3] += g[size_t(k)] * yv * yv;
                    m[4] += g[size_t(k)] * xv * yv;
                }
                for (int s = 0; s < 5; ++s) h[size_t(s)][size_t(row) * outWidth + col] = m[s];
            }
    });
    return ssimFromMoments(h, outWidth, height, g);
}

std::vector<double> heatScales(const Comparison& comparison)
{
    std::vector<double> scales;
    for (const std::vector<float>& map : comparison.layerErrorMaps) {
        double scale = 0;
        for (float e : map)
            if (std::isfinite(e)) scale = std::max(scale, double(e));
        scales.push_back(scale > 0 ? scale : 1.0);
    }
    return scales;
}

namespace {

/// `values` (each in [0, 1]) through the inferno color map.
FloatImage infernoImage(const std::vector<float>& values, int w, int h)
{
    FloatImage out;
    if (const std::string failure = oiio::door().colorMap(values, w, h, "inferno", out); !failure.empty())
        throw Error("heat map: " + failure);
    for (float& v : out.pixels) v = std::clamp(v, 0.0f, 1.0f);
    return out;
}

/// e / scale clamped to [0, 1]; non-finite errors saturate.
float normalisedError(double e, double scale) { return std::isfinite(e) ? float(std::clamp(e / scale, 0.0, 1.0)) : 1.0f; }

} // namespace

FloatImage heatMap(const Comparison& comparison, const std::vector<double>& scales)
{
    if (scales.size() != comparison.layerErrorMaps.size())
        throw ValueError("heat map: " + std::to_string(scales.size()) + " scales for " +
                         std::to_string(comparison.layerErrorMaps.size()) + " layers");
    std::vector<float> values(comparison.pixelCount(), 0.0f);
    for (size_t l = 0; l < scales.size(); ++l) {
        const std::vector<float>& map = comparison.layerErrorMaps[l];
        for (size_t i = 0; i < values.size(); ++i) values[i] = std::max(values[i], normalisedError(map[i], scales[l]));
    }
    return infernoImage(values, comparison.width, comparison.height);
}

FloatImage heatMap(const Comparison& comparison, double scale)
{
    return heatMap(comparison, std::vector<double>(comparison.layerErrorMaps.size(), scale));
}

FloatImage layerHeatMap(const Comparison& comparison, size_t layer, double scale)
{
    const std::vector<float>& map = comparison.layerErrorMaps.at(layer);
    std::vector<float> values(map.size());
    for (size_t i = 0; i < values.size(); ++i) values[i] = normalisedError(map[i], scale);
    return infernoImage(values, comparison.width, comparison.height);
}

void writeDiffImage(const Comparison& comparison, const std::vector<double>& scales, const std::string& path)
{
    FloatImage colors = heatMap(comparison, scales);
    std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : path;
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext != ".exr") {
        writeImage(colors, path);
        return;
    }
    FloatImage out(comparison.width, comparison.height, {"R", "G", "B", "error.Y"});
    for (size_t i = 0; i < comparison.pixelCount(); ++i) {
        for (int c = 0; c < 3; ++c) {
            const float v = colors.pixels[i * 3 + size_t(c)];
            out.pixels[i * 4 + size_t(c)] =
                v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
        }
        out.pixels[i * 4 + 3] = comparison.errorMap[i];
    }
    writeImage(out, path);
}

DisplayError displayError(const FloatImage& reference, const FloatImage& image, int block)
{
    if (reference.width != image.width || reference.height != image.height)
        throw IncomparableError("display error: the images differ in size");
    int ref[3], img[3];
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
        ref[c] = reference.channelIndex(names[c]);
        img[c] = image.channelIndex(names[c]);
        if (ref[c] < 0 || img[c] < 0) throw IncomparableError(std::string("display error: no channel ") + names[c]);
    }
    const int alpha = reference.channelIndex("A");
    const int w = reference.width, h = reference.height, b = std::max(1, block);
    DisplayError e;
    double total = 0;
    std::vector<double> blocks;
    for (int by = 0; by < h; by += b)
        for (int bx = 0; bx < w; bx += b) {
            double blockSum = 0;
            std::size_t blockCount = 0;
            bool anyCovered = false;
            for (int y = by; y < std::min(h, by + b); ++y)
                for (int x = bx; x < std::min(w, bx + b); ++x) {
                    const bool covered = alpha < 0 || reference.at(x, y, alpha) > 0;
                    double pixel = 0;
                    for (int c = 0; c < 3; ++c) {
                        const double d = 255.0 * (double(srgbEncode(image.at(x, y, img[c]))) -
                                                  double(srgbEncode(reference.at(x, y, ref[c]))));
                        pixel += d * d;
                    }
                    blockSum += pixel;
                    ++blockCount;
                    if (!covered) continue;
                    total += pixel;
                    ++e.pixels;
                    anyCovered = true;
                }
            // A block is what the eye sees of an 8×8 patch: its RMS is over all its
            // pixels; blocks that show nothing of the reference are left out.
            if (anyCovered) blocks.push_back(std::sqrt(blockSum / double(3 * blockCount)));
        }
    e.blocks = blocks.size();
    if (e.pixels == 0) return e;
    e.rms = std::sqrt(total / double(3 * e.pixels));
    std::sort(blocks.begin(), blocks.end());
    const std::size_t rank = std::size_t(std::ceil(0.99 * double(blocks.size())));
    e.p99Block = blocks[std::max<std::size_t>(rank, 1) - 1];
    return e;
}

std::string ssimText(double ssim) { return std::isfinite(ssim) ? formatNumber(ssim, 6) : "n/a"; }

void checkSameSize(int widthA, int heightA, int widthB, int heightB, const std::string& nameA, const std::string& nameB)
{
    if (widthA != widthB || heightA != heightB)
        throw IncomparableError(printable(nameA) + " is " + std::to_string(widthA) + "x" + std::to_string(heightA) +
                                ", " + printable(nameB) + " is " + std::to_string(widthB) + "x" +
                                std::to_string(heightB));
}

} // namespace hamilton::image
