#include "util/output_kind.h"

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/path.h"
#include "util/printable.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

namespace hamilton {

namespace {

struct KindInfo {
    OutputKind kind;
    const char* name;                     ///< "an OpenVDB volume"
    std::vector<const char*> extensions;  ///< empty: any name
};

const std::vector<KindInfo>& kinds()
{
    static const std::vector<KindInfo> table = {
        {OutputKind::Volume, "an OpenVDB volume", {".vdb"}},
        {OutputKind::Image, "an image",
         {".exr", ".png", ".jpg", ".jpeg", ".tif", ".tiff", ".hdr", ".tga", ".webp", ".bmp", ".ppm", ".pnm"}},
        {OutputKind::Mesh, "a mesh", {".ply", ".obj", ".stl"}},
        {OutputKind::Movie, "a movie", {".mp4", ".mov", ".mkv"}},
        {OutputKind::Json, "a JSON file", {".json"}},
        {OutputKind::Html, "an HTML page", {".html", ".htm"}},
        {OutputKind::Script, "a shell script", {}},
        {OutputKind::Summary, "a farm summary", {}},
    };
    return table;
}

const KindInfo& infoOf(OutputKind kind)
{
    for (const KindInfo& k : kinds())
        if (k.kind == kind) return k;
    return kinds().front();
}

std::string extensionList(const KindInfo& k)
{
    std::string list;
    for (const char* e : k.extensions) list += (list.empty() ? "" : ", ") + std::string(e);
    return list;
}

bool startsWith(const std::string& s, const char* prefix, std::size_t at = 0)
{
    const std::size_t n = std::strlen(prefix);
    return s.size() >= at + n && s.compare(at, n, prefix) == 0;
}

/// The bytes after a UTF-8 byte order mark and white space.
std::string trimmedStart(const std::string& s)
{
    std::size_t i = startsWith(s, "\xEF\xBB\xBF") ? 3 : 0;
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    return s.substr(i);
}

std::string lower(std::string s)
{
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

bool isText(const std::string& s)
{
    return std::none_of(s.begin(), s.end(), [](char c) {
        const auto u = static_cast<unsigned char>(c);
        return u == 0 || (u < 0x20 && u != '\n' && u != '\r' && u != '\t' && u != '\f');
    });
}

/// `s` (white space trimmed) opens a JSON object or array: "{" then '"' or "}", or
/// "[" then a value or "]" (a TOML table header "[volume]" is not).
bool isJsonStart(const std::string& s)
{
    if (s.empty() || (s[0] != '{' && s[0] != '[')) return false;
    const std::string rest = trimmedStart(s.substr(1));
    if (rest.empty()) return false;
    const char c = rest[0];
    if (s[0] == '{') return c == '"' || c == '}';
    return c == ']' || c == '{' || c == '[' || c == '"' || c == '-' || std::isdigit(static_cast<unsigned char>(c)) ||
           startsWith(rest, "true") || startsWith(rest, "false") || startsWith(rest, "null");
}

/// An uncompressed or RLE TGA 1.0 header (TGA has no magic; 2.0 files end in a footer).
bool isTgaHeader(const std::string& h)
{
    if (h.size() < 18) return false;
    const auto b = [&](int i) { return static_cast<unsigned char>(h[std::size_t(i)]); };
    const int type = b(2), depth = b(16);
    const int width = b(12) | (b(13) << 8), height = b(14) | (b(15) << 8);
    return b(1) <= 1 && (type == 1 || type == 2 || type == 3 || type == 9 || type == 10 || type == 11) &&
           (depth == 8 || depth == 15 || depth == 16 || depth == 24 || depth == 32) && width > 0 && height > 0;
}

/// Text whose lines (those wholly in `head`) are all OBJ statements or comments.
bool isObjText(const std::string& head)
{
    if (!isText(head)) return false;
    static const char* const kStatements[] = {"v", "vt", "vn", "vp", "f", "l", "p", "o", "g", "s", "mtllib", "usemtl"};
    std::size_t start = 0, statements = 0;
    for (std::size_t end; (end = head.find('\n', start)) != std::string::npos; start = end + 1) {
        std::string line = head.substr(start, end - start);
        if (!line.empty() && line.back() == '\r') line.pop_back();
        const std::size_t first = line.find_first_not_of(" \t");
        if (first == std::string::npos || line[first] == '#') continue;
        const std::string word = line.substr(first, line.find_first_of(" \t", first) - first);
        if (std::find_if(std::begin(kStatements), std::end(kStatements),
                         [&](const char* s) { return word == s; }) == std::end(kStatements))
            return false;
        ++statements;
    }
    // At least one statement (or our own empty mesh's closing comment), every line OBJ.
    return statements > 0 || head.find("\n# end\n") != std::string::npos;
}

/// A binary STL: 80 bytes of header, a triangle count, 50 bytes a triangle.
bool isBinaryStl(const std::string& head, unsigned long long size)
{
    if (head.size() < 84) return false;
    std::uint32_t count = 0;
    std::memcpy(&count, head.data() + 80, 4);
    return size == 84 + 50ull * count;
}

enum class Found {
    Empty, Exr, Png, Jpeg, Tiff, Hdr, Webp, Bmp, Pnm, Tga, Vdb, Ply, Stl, Obj, Mp4, Mkv, Html, Json, Script,
    Summary, Text, Binary
};

Found identify(const std::string& head, const std::string& tail, unsigned long long size)
{
    if (size == 0) return Found::Empty;
    if (startsWith(head, "\x76\x2f\x31\x01")) return Found::Exr;
    if (startsWith(head, "\x89PNG\r\n\x1a\n")) return Found::Png;
    if (startsWith(head, "\xFF\xD8\xFF")) return Found::Jpeg;
    if (head.size() >= 4 && (head.compare(0, 4, std::string("II*\0", 4)) == 0 ||
                             head.compare(0, 4, std::string("MM\0*", 4)) == 0 ||
                             head.compare(0, 4, std::string("II+\0", 4)) == 0 ||
                             head.compare(0, 4, std::string("MM\0+", 4)) == 0))
        return Found::Tiff;
    if (startsWith(head, "#?RADIANCE") || startsWith(head, "#?RGBE")) return Found::Hdr;
    if (startsWith(head, "RIFF") && startsWith(head, "WEBP", 8)) return Found::Webp;
    if (startsWith(head, "BM") && head.size() >= 26) return Found::Bmp;
    if (head.size() >= 3 && head[0] == 'P' && head[1] >= '1' && head[1] <= '6' &&
        std::isspace(static_cast<unsigned char>(head[2])))
        return Found::Pnm;
    // OpenVDB: the int32 magic 0x56444220 ("VDB "), little-endian.
    if (startsWith(head, " BDV")) return Found::Vdb;
    if (startsWith(head, "ply\n") || startsWith(head, "ply\r\n")) return Found::Ply;
    if (startsWith(head, "ftyp", 4)) return Found::Mp4;
    if (startsWith(head, "\x1a\x45\xdf\xa3")) return Found::Mkv;
    if (tail == std::string("TRUEVISION-XFILE.\0", 18)) return Found::Tga;  // the TGA 2.0 footer
    if (isBinaryStl(head, size)) return Found::Stl;
    if (startsWith(head, "solid ") && isText(head)) return Found::Stl;
    if (!isText(head)) return isTgaHeader(head) ? Found::Tga : Found::Binary;
    const std::string start = trimmedStart(head);
    const std::string lowered = lower(start.substr(0, 16));
    if (startsWith(lowered, "<!doctype html") || startsWith(lowered, "<html")) return Found::Html;
    if (isJsonStart(start)) return Found::Json;
    if (startsWith(head, "#!")) return Found::Script;
    if (startsWith(head, "scene: ")) return Found::Summary;
    if (isObjText(head)) return Found::Obj;
    return Found::Text;
}

const char* nameOf(Found f)
{
    switch (f) {
    case Found::Empty: return "nothing (an empty file)";
    case Found::Exr: return "an OpenEXR image";
    case Found::Png: return "a PNG image";
    case Found::Jpeg: return "a JPEG image";
    case Found::Tiff: return "a TIFF image";
    case Found::Hdr: return "a Radiance HDR image";
    case Found::Webp: return "a WebP image";
    case Found::Bmp: return "a BMP image";
    case Found::Pnm: return "a PNM image";
    case Found::Tga: return "a TGA image";
    case Found::Vdb: return "an OpenVDB volume";
    case Found::Ply: return "a PLY mesh";
    case Found::Stl: return "an STL mesh";
    case Found::Obj: return "an OBJ mesh";
    case Found::Mp4: return "an MP4/QuickTime movie";
    case Found::Mkv: return "a Matroska movie";
    case Found::Html: return "an HTML page";
    case Found::Json: return "JSON";
    case Found::Script: return "a script";
    case Found::Summary: return "a farm summary";
    case Found::Text: return "text";
    case Found::Binary: return "binary data of no kind Hamilton writes";
    }
    return "?";
}

bool isKind(Found f, OutputKind kind)
{
    switch (kind) {
    case OutputKind::Volume: return f == Found::Vdb;
    case OutputKind::Image:
        return f == Found::Exr || f == Found::Png || f == Found::Jpeg || f == Found::Tiff || f == Found::Hdr ||
               f == Found::Webp || f == Found::Bmp || f == Found::Pnm || f == Found::Tga;
    case OutputKind::Mesh: return f == Found::Ply || f == Found::Stl || f == Found::Obj;
    case OutputKind::Movie: return f == Found::Mp4 || f == Found::Mkv;
    case OutputKind::Json: return f == Found::Json;
    case OutputKind::Html: return f == Found::Html;
    case OutputKind::Script: return f == Found::Script;
    case OutputKind::Summary: return f == Found::Summary;
    }
    return false;
}

} // namespace

std::string describeKind(OutputKind kind)
{
    const KindInfo& k = infoOf(kind);
    return k.extensions.empty() ? k.name : std::string(k.name) + " (" + extensionList(k) + ")";
}

std::string identifyContents(const std::string& head, const std::string& tail, unsigned long long size)
{
    return nameOf(identify(head, tail, size));
}

bool contentsAreKind(const std::string& head, const std::string& tail, unsigned long long size, OutputKind kind)
{
    return isKind(identify(head, tail, size), kind);
}

void checkOutputTarget(const std::string& path, OutputKind kind)
{
    checkOutputPath(path);
    const KindInfo& k = infoOf(kind);
    const std::string ext = lowerExtension(path);
    if (!k.extensions.empty() &&
        std::none_of(k.extensions.begin(), k.extensions.end(), [&](const char* e) { return ext == e; })) {
        // "f.0001" (a pattern "f.####" without extension) has none either.
        const bool none = ext.find_first_not_of(".0123456789") == std::string::npos;
        if (kind == OutputKind::Image)  // the words of image::frameFormat, which chooses the format
            throw IoError("cannot write " + quotedName(path) + ": " +
                          (none ? std::string("no extension to choose the format by")
                                : "'" + ext + "' is not an image format Hamilton writes") +
                          "; write one of .exr (every layer), .png, .jpg, .tif, .hdr, .tga, .webp, .bmp");
        throw IoError("cannot write " + quotedName(path) + ": " + k.name + " is written here, so the name must end in " +
                      extensionList(k) + "; got " + (none ? std::string("no extension") : "'" + ext + "'"));
    }

    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) return;  // nothing there (checkOutputPath refused the rest)
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError("cannot write " + quotedName(path) + ": it exists and cannot be read to tell what it holds");
    std::string head(4096, '\0');
    in.read(head.data(), std::streamsize(head.size()));
    head.resize(std::size_t(in.gcount()));
    const unsigned long long size = std::filesystem::file_size(path, ec);
    std::string tail;
    if (!ec && size >= 18) {
        in.clear();
        in.seekg(std::streamoff(size - 18));
        tail.assign(18, '\0');
        if (!in.read(tail.data(), 18)) tail.clear();
    }
    const Found found = identify(head, tail, ec ? head.size() : size);
    if (found == Found::Empty || isKind(found, kind)) return;
    throw IoError("cannot write " + quotedName(path) + ": it exists and holds " + nameOf(found) + ", not " + k.name +
                  "; Hamilton replaces only an empty file or " + k.name +
                  " (remove the file or choose another name)");
}

} // namespace hamilton
