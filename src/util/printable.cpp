#include "util/printable.h"

#include <cstdio>

namespace hamilton {

std::string printable(std::string_view text)
{
    std::string shown;
    shown.reserve(text.size());
    for (const char c : text) {
        const unsigned char u = static_cast<unsigned char>(c);
        if (u >= 0x20 && u != 0x7f) {
            shown += c;
            continue;
        }
        char hex[8];
        std::snprintf(hex, sizeof hex, "\\x%02x", unsigned(u));
        shown += hex;
    }
    return shown;
}

std::string printableLines(std::string_view text)
{
    std::string shown;
    for (std::size_t begin = 0;;) {
        const std::size_t end = text.find('\n', begin);
        shown += printable(text.substr(begin, end == std::string_view::npos ? std::string_view::npos : end - begin));
        if (end == std::string_view::npos) return shown;
        shown += '\n';
        begin = end + 1;
    }
}

std::string quotedName(std::string_view path) { return "'" + printable(path) + "'"; }

} // namespace hamilton
