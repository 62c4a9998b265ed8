#include "util/format.h"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace hamilton {

std::string formatNumber(double v)
{
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char buf[64];
    const auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;
    return std::string(buf, end);
}

std::string formatNumber(double v, int significant)
{
    if (!std::isfinite(v)) return formatNumber(v);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*g", significant, v);
    return buf;
}

std::string formatReal(double v)
{
    std::string s = formatNumber(v);
    if (std::isfinite(v) && s.find_first_of(".e") == std::string::npos) s += ".0";
    return s;
}

std::string formatBytes(double bytes)
{
    constexpr double kMiB = double(1ull << 20), kGiB = double(1ull << 30);
    char buf[64];
    if (bytes >= kGiB) std::snprintf(buf, sizeof buf, "%.2f GiB", bytes / kGiB);
    else std::snprintf(buf, sizeof buf, "%.1f MiB", bytes / kMiB);
    return buf;
}

std::string countOf(long long count, const std::string& singular, const std::string& plural)
{
    return std::to_string(count) + " " + (count == 1 ? singular : plural.empty() ? singular + "s" : plural);
}

} // namespace hamilton
