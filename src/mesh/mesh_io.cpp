#include "mesh/mesh_io.h"

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/path.h"
#include "util/printable.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

namespace hamilton::mesh {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the PLY and STL writers store host-order floats");

namespace {

/// A FILE* on the temporary with a large buffer; every write is checked.
class Writer {
public:
    explicit Writer(AtomicOutput& out) : mOut(out)
    {
        mFile = std::fopen(out.temporaryPath().c_str(), "wb");
        if (!mFile) out.fail(std::strerror(errno));
        std::setvbuf(mFile, nullptr, _IOFBF, 1 << 20);
    }
    ~Writer()
    {
        if (mFile) std::fclose(mFile);
    }
    Writer(const Writer&) = delete;
    Writer& operator=(const Writer&) = delete;

    void write(const void* data, size_t bytes)
    {
        if (bytes && std::fwrite(data, 1, bytes, mFile) != bytes) fail();
    }
    void write(const std::string& s) { write(s.data(), s.size()); }
    /// Flushes and closes; throws on a failed write or close.
    void close()
    {
        const bool bad = std::fflush(mFile) != 0 || std::ferror(mFile);
        const bool closeFailed = std::fclose(mFile) != 0;
        mFile = nullptr;
        if (bad || closeFailed) mOut.fail("the write failed");
    }

private:
    [[noreturn]] void fail()
    {
        const std::string reason = std::strerror(errno);
        std::fclose(mFile);
        mFile = nullptr;
        mOut.fail(reason);
    }
    AtomicOutput& mOut;
    std::FILE* mFile = nullptr;
};

/// Appends bytes of a trivially copyable value.
template <typename T>
void put(std::string& buffer, const T& value)
{
    buffer.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

void putFloat(std::string& buffer, float v)
{
    char text[32];
    const auto result = std::to_chars(text, text + sizeof text, v);
    buffer.append(text, result.ptr);
}

void putInt(std::string& buffer, uint64_t v)
{
    char text[24];
    const auto result = std::to_chars(text, text + sizeof text, v);
    buffer.append(text, result.ptr);
}

constexpr size_t kChunk = 1 << 20; ///< bytes gathered before each write

std::string countsLine(const Mesh& mesh)
{
    return "hamilton vertices " + std::to_string(mesh.points.size()) + " triangles " +
           std::to_string(mesh.triangles.size()) + " quads " + std::to_string(mesh.quads.size());
}

void writePly(Writer& w, const Mesh& mesh, const std::string& tag)
{
    std::string header = "ply\nformat binary_little_endian 1.0\ncomment " + tag + "\ncomment " + countsLine(mesh) +
                         "\nelement vertex " + std::to_string(mesh.points.size()) +
                         "\nproperty float x\nproperty float y\nproperty float z\n";
    const bool normals = !mesh.normals.empty(), iterations = !mesh.iterations.empty(), colors = !mesh.colors.empty();
    if (normals) header += "property float nx\nproperty float ny\nproperty float nz\n";
    if (iterations) header += "property float iterations\n";
    if (colors) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    header += "element face " + std::to_string(mesh.triangles.size() + mesh.quads.size()) +
              "\nproperty list uchar int vertex_indices\nend_header\n";
    w.write(header);
    std::string buffer;
    buffer.reserve(kChunk + 64);
    const auto flush = [&](bool always) {
        if (always || buffer.size() >= kChunk) {
            w.write(buffer);
            buffer.clear();
        }
    };
    for (size_t i = 0; i < mesh.points.size(); ++i) {
        const Vec3f& p = mesh.points[i];
        put(buffer, p.x), put(buffer, p.y), put(buffer, p.z);
        if (normals) put(buffer, mesh.normals[i].x), put(buffer, mesh.normals[i].y), put(buffer, mesh.normals[i].z);
        if (iterations) put(buffer, mesh.iterations[i]);
        if (colors) buffer.append(reinterpret_cast<const char*>(mesh.colors[i].data()), 3);
        flush(false);
    }
    for (const auto& t : mesh.triangles) {
        put(buffer, uint8_t(3));
        for (uint32_t i : t) put(buffer, int32_t(i));
        flush(false);
    }
    for (const auto& q : mesh.quads) {
        put(buffer, uint8_t(4));
        for (uint32_t i : q) put(buffer, int32_t(i));
        flush(false);
    }
    flush(true);
}

void writeObj(Writer& w, const Mesh& mesh, const std::string& tag)
{
    std::string buffer = "# " + tag + "\n# " + countsLine(mesh) + "\n";
    buffer.reserve(kChunk + 256);
    const bool normals = !mesh.normals.empty();
    const auto flush = [&](bool always) {
        if (always || buffer.size() >= kChunk) {
            w.write(buffer);
            buffer.clear();
        }
    };
    // OBJ is Y-up by convention, and importers convert it (Blender's default: forward
    // −Z, up Y, so a file's (X, Y, Z) lands at (X, −Z, Y)). A point (x, y, z) is written
    // (x, z, −y), so that it lands at (x, y, z), where the PLY, the STL and the VDB,
    // which importers take as they are, put it.
    const auto putVector = [&](const char* key, const Vec3f& v, const std::array<uint8_t, 3>* color) {
        buffer += key;
        putFloat(buffer, v.x);
        buffer += ' ';
        putFloat(buffer, v.z);
        buffer += ' ';
        putFloat(buffer, -v.y);
        if (color)
            for (uint8_t c : *color) {
                buffer += ' ';
                putFloat(buffer, float(c) / 255.0f);
            }
        buffer += '\n';
        flush(false);
    };
    // Colors as the common extension "v x y z r g b", r g b in [0, 1] (sRGB, as PLY's).
    for (size_t i = 0; i < mesh.points.size(); ++i) putVector("v ", mesh.points[i], mesh.colors.empty() ? nullptr : &mesh.colors[i]);
    if (normals)
        for (const Vec3f& n : mesh.normals) putVector("vn ", n, nullptr);
    const auto putFace = [&](const uint32_t* c, size_t n) {
        buffer += 'f';
        for (size_t k = 0; k < n; ++k) {
            buffer += ' ';
            putInt(buffer, uint64_t(c[k]) + 1);
            if (normals) {
                buffer += "//";
                putInt(buffer, uint64_t(c[k]) + 1);
            }
        }
        buffer += '\n';
        flush(false);
    };
    for (const auto& t : mesh.triangles) putFace(t.data(), 3);
    for (const auto& q : mesh.quads) putFace(q.data(), 4);
    buffer += "# end\n";
    flush(true);
}

/// The two triangles of quad (a, b, c, d), split along its shorter diagonal.
void splitQuad(const Mesh& mesh, const std::array<uint32_t, 4>& q, std::array<uint32_t, 3> out[2])
{
    const auto dist2 = [&](uint32_t i, uint32_t j) {
        const Vec3d d = Vec3d(mesh.points[i]) - Vec3d(mesh.points[j]);
        return dot(d, d);
    };
    if (dist2(q[0], q[2]) <= dist2(q[1], q[3])) {
        out[0] = {q[0], q[1], q[2]};
        out[1] = {q[0], q[2], q[3]};
    } else {
        out[0] = {q[0], q[1], q[3]};
        out[1] = {q[1], q[2], q[3]};
    }
}

void writeStl(Writer& w, const Mesh& mesh, const std::string& tag)
{
    const size_t count = fileFaceCount(mesh, MeshFormat::Stl);
    if (count > UINT32_MAX) throw ValueError("an STL file holds at most 4294967295 triangles, this mesh has " +
                                             std::to_string(count));
    std::string buffer = tag;
    buffer.resize(80, ' ');
    put(buffer, uint32_t(count));
    buffer.reserve(kChunk + 64);
    const auto putTriangle = [&](const std::array<uint32_t, 3>& t) {
        const Vec3d a(mesh.points[t[0]]), b(mesh.points[t[1]]), c(mesh.points[t[2]]);
        const Vec3d n = cross(b - a, c - a);
        const double len = length(n);
        const Vec3f normal = len > 0 ? Vec3f(n / len) : Vec3f();
        put(buffer, normal.x), put(buffer, normal.y), put(buffer, normal.z);
        for (uint32_t i : t) put(buffer, mesh.points[i].x), put(buffer, mesh.points[i].y), put(buffer, mesh.points[i].z);
        put(buffer, uint16_t(0));
        if (buffer.size() >= kChunk) {
            w.write(buffer);
            buffer.clear();
        }
    };
    for (const auto& t : mesh.triangles) putTriangle(t);
    for (const auto& q : mesh.quads) {
        std::array<uint32_t, 3> halves[2];
        splitQuad(mesh, q, halves);
        putTriangle(halves[0]);
        putTriangle(halves[1]);
    }
    w.write(buffer);
}

uintmax_t fileSize(const std::string& path)
{
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) return 0;
    const uintmax_t size = std::filesystem::file_size(path, ec);
    return ec ? 0 : size;
}

/// Parses "hamilton vertices V triangles T quads Q".
bool parseCounts(const std::string& line, uint64_t& v, uint64_t& t, uint64_t& q)
{
    std::istringstream in(line);
    std::string a, b, c, d;
    return bool(in >> a >> b >> v >> c >> t >> d >> q) && a == "hamilton" && b == "vertices" && c == "triangles" &&
           d == "quads" && (in >> std::ws).eof();
}

bool isPlyComplete(const std::string& path, const std::string& tag)
{
    std::ifstream in(path, std::ios::binary);
    std::string line;
    std::vector<std::string> lines;
    size_t headerBytes = 0;
    while (std::getline(in, line) && lines.size() < 64) {
        headerBytes += line.size() + 1;
        lines.push_back(line);
        if (line == "end_header") break;
    }
    if (lines.size() < 4 || lines.front() != "ply" || lines.back() != "end_header" ||
        lines[1] != "format binary_little_endian 1.0" || lines[2] != "comment " + tag)
        return false;
    uint64_t v = 0, t = 0, q = 0, faces = 0, vertexFloats = 0, vertexBytes = 0;
    if (!parseCounts(lines[3].substr(std::min<size_t>(8, lines[3].size())), v, t, q) ||
        lines[3].rfind("comment ", 0) != 0)
        return false;
    bool inVertex = false, haveVertex = false, haveFace = false;
    for (const std::string& l : lines) {
        if (l == "element vertex " + std::to_string(v)) inVertex = haveVertex = true;
        else if (l == "element face " + std::to_string(t + q)) inVertex = false, haveFace = true, faces = t + q;
        else if (inVertex && l.rfind("property float ", 0) == 0) ++vertexFloats;
        else if (inVertex && l.rfind("property uchar ", 0) == 0) ++vertexBytes;
    }
    if (!haveVertex || !haveFace || vertexFloats < 3) return false;
    (void)faces;
    const uint64_t expected = headerBytes + v * (vertexFloats * 4 + vertexBytes) + t * 13 + q * 17;
    return fileSize(path) == expected;
}

bool isStlComplete(const std::string& path, const std::string& tag)
{
    std::ifstream in(path, std::ios::binary);
    char header[84];
    if (!in.read(header, sizeof header)) return false;
    std::string padded = tag;
    padded.resize(80, ' ');
    if (std::memcmp(header, padded.data(), 80) != 0) return false;
    uint32_t count = 0;
    std::memcpy(&count, header + 80, 4);
    return fileSize(path) == 84 + 50 * uint64_t(count);
}

bool isObjComplete(const std::string& path, const std::string& tag)
{
    std::ifstream in(path, std::ios::binary);
    std::string line;
    if (!std::getline(in, line) || line != "# " + tag) return false;
    uint64_t v = 0, t = 0, q = 0;
    if (!std::getline(in, line) || line.rfind("# ", 0) != 0 || !parseCounts(line.substr(2), v, t, q)) return false;
    uint64_t vertices = 0, faces = 0;
    std::string last;
    while (std::getline(in, line)) {
        if (line.rfind("v ", 0) == 0) ++vertices;
        else if (line.rfind("f ", 0) == 0) ++faces;
        last = line;
    }
    // getline stops on the final newline: a file cut inside its last line still
    // ends "# end" only if the newline was written, which the check below demands.
    in.clear();
    in.seekg(-1, std::ios::end);
    char final = 0;
    in.get(final);
    return vertices == v && faces == t + q && last == "# end" && final == '\n';
}

} // namespace

MeshFormat meshFormatFor(const std::string& path)
{
    const std::string ext = lowerExtension(path);
    if (ext == ".ply") return MeshFormat::Ply;
    if (ext == ".obj") return MeshFormat::Obj;
    if (ext == ".stl") return MeshFormat::Stl;
    throw ValueError("cannot write " + quotedName(path) + ": meshes are written as .ply, .obj or .stl (got " +
                     (ext.empty() ? std::string("no extension") : "'" + ext + "'") + ")");
}

size_t fileFaceCount(const Mesh& mesh, MeshFormat format)
{
    return mesh.triangles.size() + mesh.quads.size() * (format == MeshFormat::Stl ? 2 : 1);
}

void writeMesh(const std::string& path, const Mesh& mesh, const std::string& tag)
{
    const MeshFormat format = meshFormatFor(path);
    if (tag.size() > kMaxTagLength ||
        std::any_of(tag.begin(), tag.end(), [](char c) { return c < 0x20 || c > 0x7e; }))
        throw ValueError("mesh tag: expected at most " + std::to_string(kMaxTagLength) +
                         " printable ASCII characters, got '" + tag + "'");
    if (mesh.points.size() > size_t(INT32_MAX))
        throw ValueError("a mesh file holds at most 2147483647 points, this mesh has " +
                         std::to_string(mesh.points.size()));
    AtomicOutput out(path, OutputKind::Mesh);
    {
        Writer w(out);
        switch (format) {
        case MeshFormat::Ply: writePly(w, mesh, tag); break;
        case MeshFormat::Obj: writeObj(w, mesh, tag); break;
        case MeshFormat::Stl: writeStl(w, mesh, tag); break;
        }
        w.close();
    }
    out.commit();
}

bool isMeshFileComplete(const std::string& path, const std::string& tag)
{
    if (fileSize(path) == 0) return false;
    switch (meshFormatFor(path)) {
    case MeshFormat::Ply: return isPlyComplete(path, tag);
    case MeshFormat::Obj: return isObjComplete(path, tag);
    case MeshFormat::Stl: return isStlComplete(path, tag);
    }
    return false;
}

} // namespace hamilton::mesh
