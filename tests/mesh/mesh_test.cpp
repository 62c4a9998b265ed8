// Meshes of the level set (issue 16): watertight, outward, the right volume, and every
// file format read back by the readers below, written here from the format
// specifications (PLY 1.0 binary little-endian, Wavefront OBJ, binary STL), not from
// mesh_io.cpp.

#include "mesh/mesh.h"
#include "mesh/mesh_io.h"
#include "util/format.h"

#include "fractal/volume.h"
#include "util/error.h"

#include "../render/sphere_volume.h"

#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <unistd.h>

using namespace hamilton;
using namespace hamilton::mesh;

namespace {

constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------
// Independent readers.

struct ReadMesh {
    std::vector<Vec3d> points;
    std::vector<Vec3d> normals;
    std::vector<float> iterations;
    std::vector<std::vector<uint32_t>> faces;
    std::vector<std::string> comments;
};

std::string slurp(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

template <typename T>
T take(const std::string& bytes, size_t& at)
{
    T v;
    if (at + sizeof(T) > bytes.size()) throw std::runtime_error("file too short");
    std::memcpy(&v, bytes.data() + at, sizeof(T));
    at += sizeof(T);
    return v;
}

ReadMesh readPly(const std::string& path)
{
    const std::string bytes = slurp(path);
    const size_t end = bytes.find("end_header\n");
    if (end == std::string::npos) throw std::runtime_error("no end_header");
    std::istringstream header(bytes.substr(0, end));
    std::string line;
    size_t vertices = 0, faces = 0;
    std::vector<std::string> props;
    std::string element;
    ReadMesh m;
    std::getline(header, line);
    EXPECT_EQ(line, "ply");
    while (std::getline(header, line)) {
        std::istringstream w(line);
        std::string key;
        w >> key;
        if (key == "format") {
            std::string f;
            w >> f;
            EXPECT_EQ(f, "binary_little_endian");
        } else if (key == "comment") {
            m.comments.push_back(line.substr(8));
        } else if (key == "element") {
            size_t n;
            w >> element >> n;
            (element == "vertex" ? vertices : faces) = n;
        } else if (key == "property") {
            std::string type, name;
            w >> type;
            if (type == "list") {
                std::string countType, indexType;
                w >> countType >> indexType >> name;
                EXPECT_EQ(countType, "uchar");
                EXPECT_EQ(indexType, "int");
                EXPECT_EQ(name, "vertex_indices");
            } else {
                w >> name;
                EXPECT_EQ(type, "float");
                EXPECT_EQ(element, "vertex");
                props.push_back(name);
            }
        }
    }
    size_t at = end + 11;
    for (size_t i = 0; i < vertices; ++i) {
        std::map<std::string, float> v;
        for (const std::string& p : props) v[p] = take<float>(bytes, at);
        m.points.push_back(Vec3d(v["x"], v["y"], v["z"]));
        if (v.count("nx")) m.normals.push_back(Vec3d(v["nx"], v["ny"], v["nz"]));
        if (v.count("iterations")) m.iterations.push_back(v["iterations"]);
    }
    for (size_t i = 0; i < faces; ++i) {
        const uint8_t n = take<uint8_t>(bytes, at);
        std::vector<uint32_t> f;
        for (int k = 0; k < n; ++k) f.push_back(uint32_t(take<int32_t>(bytes, at)));
        m.faces.push_back(f);
    }
    EXPECT_EQ(at, bytes.size()) << "bytes after the last face";
    return m;
}

ReadMesh readObj(const std::string& path)
{
    std::ifstream in(path);
    std::string line;
    ReadMesh m;
    while (std::getline(in, line)) {
        std::istringstream w(line);
        std::string key;
        w >> key;
        if (key == "#") m.comments.push_back(line.substr(2));
        else if (key == "v" || key == "vn") {
            float x, y, z; // the file holds floats in shortest round-trip decimals
            w >> x >> y >> z;
            // OBJ is Y-up: the file's (X, Y, Z) is our (X, −Z, Y) (mesh_io.cpp).
            (key == "v" ? m.points : m.normals).push_back(Vec3d(x, -z, y));
        } else if (key == "f") {
            std::vector<uint32_t> f;
            std::string corner;
            while (w >> corner) {
                const size_t slash = corner.find("//");
                if (slash != std::string::npos) {
                    EXPECT_EQ(corner.substr(0, slash), corner.substr(slash + 2));
                }
                f.push_back(uint32_t(std::stoul(corner.substr(0, slash)) - 1)); // OBJ counts from 1
            }
            m.faces.push_back(f);
        }
    }
    return m;
}

/// Binary STL: facets of three corners each; corners with the same coordinates are
/// welded into one point (STL stores no indices).
ReadMesh readStl(const std::string& path, std::vector<Vec3d>* facetNormals = nullptr)
{
    const std::string bytes = slurp(path);
    ReadMesh m;
    m.comments.push_back(bytes.substr(0, 80));
    size_t at = 80;
    const uint32_t count = take<uint32_t>(bytes, at);
    EXPECT_EQ(bytes.size(), 84 + 50 * size_t(count));
    std::map<std::array<float, 3>, uint32_t> index;
    for (uint32_t i = 0; i < count; ++i) {
        float n[3];
        for (float& c : n) c = take<float>(bytes, at);
        if (facetNormals) facetNormals->push_back(Vec3d(n[0], n[1], n[2]));
        std::vector<uint32_t> f;
        for (int k = 0; k < 3; ++k) {
            std::array<float, 3> p;
            for (float& c : p) c = take<float>(bytes, at);
            const auto [it, inserted] = index.emplace(p, uint32_t(m.points.size()));
            if (inserted) m.points.push_back(Vec3d(p[0], p[1], p[2]));
            f.push_back(it->second);
        }
        m.faces.push_back(f);
        take<uint16_t>(bytes, at);
    }
    return m;
}

/// Edge counts and the enclosed volume, computed from faces alone.
struct Topology {
    size_t edges = 0, notTwice = 0, sameDirection = 0;
    double volume = 0; ///< Σ det(p0, pk, pk+1)/6 over the fan of every face (divergence theorem)
    Vec3d lo{1e30, 1e30, 1e30}, hi{-1e30, -1e30, -1e30};
};

Topology topology(const ReadMesh& m)
{
    std::map<std::pair<uint32_t, uint32_t>, int> directed;
    Topology t;
    for (const auto& f : m.faces) {
        for (size_t k = 0; k < f.size(); ++k) ++directed[{f[k], f[(k + 1) % f.size()]}];
        for (size_t k = 1; k + 1 < f.size(); ++k)
            t.volume += dot(m.points[f[0]], cross(m.points[f[k]], m.points[f[k + 1]])) / 6;
    }
    std::map<std::pair<uint32_t, uint32_t>, int> undirected;
    for (const auto& [e, n] : directed) {
        undirected[{std::min(e.first, e.second), std::max(e.first, e.second)}] += n;
        // Consistent orientation: each edge once in each direction.
        if (n != 1 || directed.count({e.second, e.first}) == 0) ++t.sameDirection;
    }
    t.edges = undirected.size();
    for (const auto& [e, n] : undirected) t.notTwice += n != 2;
    for (const Vec3d& p : m.points)
        for (int a = 0; a < 3; ++a) t.lo[a] = std::min(t.lo[a], p[a]), t.hi[a] = std::max(t.hi[a], p[a]);
    return t;
}

std::string tempDir()
{
    const std::string dir = std::string(HAMILTON_BINARY_DIR) + "/tests/mesh/tmp-" + std::to_string(::getpid());
    std::filesystem::create_directories(dir);
    return dir;
}

fractal::Volume classicVolume(int n, VolumeParams volume = {})
{
    FractalParams f;
    f.c = Quatd(-0.291, -0.399, 0.339, 0.437);
    volume.voxelSize = 3.0 / n;
    return fractal::buildVolume(f, volume);
}

// ---------------------------------------------------------------------------------

TEST(Mesh, SphereIsWatertightOutwardAndHasTheAnalyticVolume)
{
    const double r = 1.0, h = 0.05;
    const fractal::Volume sphere = render::testing::sphereVolume(r, openvdb::Vec3f(0.1f, -0.2f, 0.3f), h);
    const Vec3d centre(0.1, -0.2, 0.3);
    for (double adaptivity : {0.0, 0.1, 0.3}) {
        SCOPED_TRACE("adaptivity " + std::to_string(adaptivity));
        MeshOptions options;
        options.adaptivity = adaptivity;
        options.normals = true;
        const Mesh m = meshVolume(sphere, options);
        const MeshStats s = meshStats(m);
        EXPECT_TRUE(s.isWatertight()) << s;
        // Vertices lie on the zero crossing of the trilinear field of a sampled
        // distance (error ≤ h²/(8r) per axis for a sphere) or, adaptively, on merged
        // polygons: within h²/(2r) = 0.00125 of the sphere at adaptivity 0; merged
        // vertices (OpenVDB places them by the merged cells' average) within h/4.
        // At 0.3 merged polygons cut chords up to several voxels long: no bound is
        // derived there (measured: 9 % less volume at 20 voxels per radius).
        const double tol = adaptivity == 0 ? h * h / (2 * r) : h / 4;
        const double exact = 4.0 / 3.0 * kPi * r * r * r;
        if (adaptivity <= 0.1) {
            double worst = 0;
            for (const Vec3f& p : m.points) worst = std::max(worst, std::abs(length(Vec3d(p) - centre) - r));
            EXPECT_LE(worst, tol);
            // Volume: the mesh is within the tolerance above of the sphere everywhere, so
            // |V − 4/3 π r³| ≤ 4π r² · tol.
            EXPECT_NEAR(s.signedVolume, exact, 4 * kPi * r * r * tol);
        }
        EXPECT_GT(s.signedVolume, 0);
        // Normals point out: along the radius to within the gradient's error.
        double minDot = 1;
        for (size_t i = 0; i < m.points.size(); ++i)
            minDot = std::min(minDot, dot(Vec3d(m.normals[i]), normalize(Vec3d(m.points[i]) - centre)));
        EXPECT_GT(minDot, 0.99);
        if (adaptivity == 0) {
            EXPECT_EQ(s.triangles, 0u); // uniform meshing: quads only
        }
    }
}

TEST(Mesh, AdaptivityReducesPolygonsAndRefusesOutOfRange)
{
    const fractal::Volume sphere = render::testing::sphereVolume(1.0, openvdb::Vec3f(0), 0.05);
    MeshOptions a0, a3;
    a3.adaptivity = 0.3;
    const MeshStats s0 = meshStats(meshVolume(sphere, a0)), s3 = meshStats(meshVolume(sphere, a3));
    EXPECT_LT(s3.triangles + s3.quads, (s0.triangles + s0.quads) / 2) << s0 << "\n" << s3;
    for (double bad : {-0.1, 1.5, std::nan("")}) {
        MeshOptions o;
        o.adaptivity = bad;
        try {
            meshVolume(sphere, o);
            ADD_FAILURE() << "adaptivity " << bad << " accepted";
        } catch (const ValueError& e) {
            EXPECT_EQ(std::string(e.what()).substr(0, 37), "adaptivity: expected a value in [0, 1");
        }
    }
}

TEST(Mesh, FractalFrameIsWatertightWithOutwardNormals)
{
    const int n = 96;
    const fractal::Volume v = classicVolume(n);
    const double h = v.voxelSize;
    MeshOptions options;
    options.normals = true;
    const Mesh m = meshVolume(v, options);
    const MeshStats s = meshStats(m);
    EXPECT_TRUE(s.isWatertight()) << s;
    // The enclosed volume against a count of the voxels inside (value < 0, tiles
    // included): both measure the same set to within the shell of voxels the surface
    // crosses, i.e. within h/2 × the mesh's surface area.
    double area = 0;
    for (const auto& q : m.quads)
        area += 0.5 * length(cross(Vec3d(m.points[q[2]]) - Vec3d(m.points[q[0]]),
                                   Vec3d(m.points[q[3]]) - Vec3d(m.points[q[1]])));
    for (const auto& t : m.triangles)
        area += 0.5 * length(cross(Vec3d(m.points[t[1]]) - Vec3d(m.points[t[0]]),
                                   Vec3d(m.points[t[2]]) - Vec3d(m.points[t[0]])));
    double inside = 0;
    for (auto it = v.surface->cbeginValueAll(); it; ++it)
        if (*it < 0) inside += double(it.getVoxelCount());
    inside *= h * h * h;
    EXPECT_GT(s.signedVolume, 0);
    EXPECT_NEAR(s.signedVolume, inside, 0.5 * h * area) << "area " << area;
    // Outward, two ways. (1) The field grows along the normal: s(p + h n) > s(p − h n)
    // (the vertices of dual contouring are averaged edge crossings, not on the trilinear
    // zero set, so the sign of s(p ± step) itself is no test). (2) The vertex normal
    // (from the grid) agrees with the area-weighted normal of the faces around the
    // vertex (from the winding): two independent definitions of "out".
    const openvdb::FloatGrid::ConstAccessor acc = v.surface->getConstAccessor();
    const auto value = [&](const Vec3d& q) {
        return openvdb::tools::BoxSampler::sample(acc, v.surface->transform().worldToIndex({q.x, q.y, q.z}));
    };
    std::vector<Vec3d> faceNormal(m.points.size());
    for (const auto& q : m.quads) {
        const Vec3d a = cross(Vec3d(m.points[q[2]]) - Vec3d(m.points[q[0]]), Vec3d(m.points[q[3]]) - Vec3d(m.points[q[1]]));
        for (uint32_t i : q) faceNormal[i] += a;
    }
    size_t downhill = 0, againstFaces = 0;
    for (size_t i = 0; i < m.points.size(); ++i) {
        const Vec3d p(m.points[i]), nrm(m.normals[i]);
        downhill += !(value(p + nrm * h) > value(p - nrm * h));
        againstFaces += !(dot(nrm, faceNormal[i]) > 0);
    }
    std::printf("of %zu vertices: %zu downhill, %zu against their faces\n", m.points.size(), downhill, againstFaces);
    // Allowances: the gradient of the trilinear field and the faces' normal disagree at
    // voxel-sized features (thin sheets, saddles of the field); at 96³ (ε half a voxel)
    // measured 16 (0.07 %) and 280 (1.3 %) of 22224; reversed normals fail ~99 %.
    EXPECT_LT(double(downhill), 0.005 * double(m.points.size()));
    EXPECT_LT(double(againstFaces), 0.03 * double(m.points.size()));
    // The smooth count n + 1 − log₂(ln|z| / ln R) lies in (n, n + 1] for escape at
    // step n ≤ N, and is N inside: trilinear samples stay in [0, N + 1].
    ASSERT_EQ(m.iterations.size(), m.points.size());
    for (float it : m.iterations) ASSERT_TRUE(it >= 0 && it <= 11) << it;
}

TEST(Mesh, EveryFaceOfAnyBoxIsCappedWatertightAndOutward)
{
    // Issue 27: bounds that cut the set off the leaves' grid left the upper faces open
    // (660 boundary edges for z <= 0.1 at 256³): a leaf the face cuts whose part in
    // the box was wholly inside had no active voxel and was dropped. Boxes cutting
    // one, two and all six faces, at voxel sizes whose faces fall on and off leaf
    // boundaries, at adaptivity 0 and 0.5.
    const std::vector<std::pair<Vec3d, Vec3d>> boxes = {
        {{-1.5, -1.5, -1.5}, {1.5, 1.5, 0.1}},
        {{-0.8, -0.8, -0.8}, {0.8, 0.8, 0.8}},
        {{-0.5, -1.5, -1.5}, {1.5, 1.5, 1.5}},
        {{-1.5, -0.3, -1.5}, {0.37, 1.5, 0.55}}};
    for (const auto& [lo, hi] : boxes)
        for (int n : {96, 101})
            for (double adaptivity : {0.0, 0.5}) {
                SCOPED_TRACE("box " + formatNumber(lo.x) + " " + formatNumber(lo.y) + " " + formatNumber(lo.z) +
                             " .. " + formatNumber(hi.x) + " " + formatNumber(hi.y) + " " + formatNumber(hi.z) +
                             ", " + std::to_string(n) + " voxels, adaptivity " + formatNumber(adaptivity));
                VolumeParams cut;
                cut.boundsMin = lo;
                cut.boundsMax = hi;
                const fractal::Volume v = classicVolume(n, cut);
                ASSERT_FALSE(fractal::cutFaces(v).empty()); // the box does cut the set
                MeshOptions options;
                options.adaptivity = adaptivity;
                const MeshStats s = meshStats(meshVolume(v, options));
                EXPECT_TRUE(s.isWatertight()) << s;
                EXPECT_GT(s.signedVolume, 0) << s; // faces point out
                // The caps lie at most half a voxel beyond the box.
                for (int a = 0; a < 3; ++a) {
                    EXPECT_GE(s.boundsMin[a], lo[a] - v.voxelSize);
                    EXPECT_LE(s.boundsMax[a], hi[a] + v.voxelSize);
                }
            }
}

TEST(Mesh, BoxCuttingTheSetIsCappedHalfAVoxelBeyondIt)
{
    VolumeParams cut;
    cut.boundsMax = Vec3d(1.5, 1.5, 0.0); // the set reaches z ≈ ±0.8
    const fractal::Volume v = classicVolume(96, cut);
    const double h = v.voxelSize;
    const MeshStats s = meshStats(meshVolume(v));
    EXPECT_TRUE(s.isWatertight()) << s;
    EXPECT_GT(s.signedVolume, 0);
    // The last sampled voxel centres at z = −h (index ceil(0/h) − 1), the added shell
    // of outside voxels at z = 0: the cap lies between, at z = −h/2 where the last
    // voxel holds −band·h (interior), a little lower where it holds a nearer value.
    EXPECT_LE(s.boundsMax.z, 0.0);
    EXPECT_NEAR(s.boundsMax.z, -h / 2, 0.05 * h);
    // Without the shell the interior tiles at the cut meet the background unmeshed:
    // the same grid meshed directly by OpenVDB is open (the reason for closedAtBox).
    std::vector<openvdb::Vec3s> points;
    std::vector<openvdb::Vec4I> quads;
    openvdb::tools::volumeToMesh(*v.surface, points, quads, 0.0);
    Mesh raw;
    for (const openvdb::Vec3s& p : points) raw.points.push_back(Vec3f(p.x(), p.y(), p.z()));
    for (const openvdb::Vec4I& q : quads) raw.quads.push_back({q[0], q[1], q[2], q[3]});
    EXPECT_GT(meshStats(raw).boundaryEdges, 0u);
}

TEST(Mesh, EveryFormatReadsBack)
{
    const std::string dir = tempDir();
    const fractal::Volume v = classicVolume(64);
    MeshOptions options;
    options.adaptivity = 0.1; // quads and triangles
    options.normals = true;
    const Mesh m = meshVolume(v, options);
    const MeshStats s = meshStats(m);
    ASSERT_GT(s.triangles, 0u);
    ASSERT_GT(s.quads, 0u);
    const std::string tag = "hamilton test mesh frame 1";
    for (const char* ext : {".ply", ".obj", ".stl"}) {
        SCOPED_TRACE(ext);
        const std::string path = dir + "/m" + ext;
        writeMesh(path, m, tag);
        EXPECT_TRUE(isMeshFileComplete(path, tag));
        EXPECT_FALSE(isMeshFileComplete(path, tag + "x")) << "another tag is another mesh";
        ReadMesh r;
        if (std::string(ext) == ".ply") r = readPly(path);
        if (std::string(ext) == ".obj") r = readObj(path);
        if (std::string(ext) == ".stl") r = readStl(path);
        EXPECT_EQ(r.comments.at(0).substr(0, tag.size()), tag);
        EXPECT_EQ(r.points.size(), m.points.size());
        const size_t faces = std::string(ext) == ".stl" ? s.triangles + 2 * s.quads : s.triangles + s.quads;
        EXPECT_EQ(r.faces.size(), faces);
        const Topology t = topology(r);
        EXPECT_EQ(t.notTwice, 0u);
        EXPECT_EQ(t.sameDirection, 0u);
        // The same surface: split quads enclose a slightly different volume than the
        // quads' fans (at most a sliver per quad); bounds are exact (floats round trip).
        EXPECT_NEAR(t.volume, s.signedVolume, 1e-3 * s.signedVolume);
        for (int a = 0; a < 3; ++a) {
            EXPECT_EQ(t.lo[a], s.boundsMin[a]);
            EXPECT_EQ(t.hi[a], s.boundsMax[a]);
        }
        if (std::string(ext) != ".stl") {
            ASSERT_EQ(r.normals.size(), m.points.size());
            for (size_t i = 0; i < m.points.size(); ++i) ASSERT_EQ(Vec3f(r.normals[i]), m.normals[i]);
        }
        if (std::string(ext) == ".ply") {
            EXPECT_EQ(r.iterations, m.iterations);
        }
    }
    // STL facet normals are the right-hand normals of their corners (outward).
    std::vector<Vec3d> facetNormals;
    const ReadMesh stl = readStl(dir + "/m.stl", &facetNormals);
    size_t agree = 0;
    for (size_t i = 0; i < stl.faces.size(); ++i) {
        const auto& f = stl.faces[i];
        const Vec3d n = cross(stl.points[f[1]] - stl.points[f[0]], stl.points[f[2]] - stl.points[f[0]]);
        agree += length(n) == 0 || dot(n, facetNormals[i]) > 0;
    }
    EXPECT_EQ(agree, stl.faces.size());
    std::filesystem::remove_all(dir);
}

TEST(Mesh, ScaleAndSizeInMillimetres)
{
    const std::string dir = tempDir();
    const fractal::Volume sphere = render::testing::sphereVolume(1.0, openvdb::Vec3f(0), 0.1);
    const MeshStats unit = meshStats(meshVolume(sphere));
    MeshOptions inches;
    inches.scale = 25.4;
    writeMesh(dir + "/s.stl", meshVolume(sphere, inches), "scaled");
    const Topology t = topology(readStl(dir + "/s.stl"));
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(t.hi[a] - t.lo[a], 25.4 * (unit.boundsMax[a] - unit.boundsMin[a]), 1e-4);
    EXPECT_NEAR(t.volume, 25.4 * 25.4 * 25.4 * unit.signedVolume, 1e-3 * t.volume);
    MeshOptions fit;
    fit.fitSize = 80; // millimetres across the largest extent
    const Mesh m = meshVolume(sphere, fit);
    writeMesh(dir + "/f.ply", m, "fit");
    const Topology f = topology(readPly(dir + "/f.ply"));
    EXPECT_NEAR(std::max({f.hi.x - f.lo.x, f.hi.y - f.lo.y, f.hi.z - f.lo.z}), 80.0, 1e-4);
    EXPECT_NEAR(m.scale, 80.0 / std::max({unit.boundsMax.x - unit.boundsMin.x, unit.boundsMax.y - unit.boundsMin.y,
                                          unit.boundsMax.z - unit.boundsMin.z}),
                1e-9);
    std::filesystem::remove_all(dir);
}

TEST(Mesh, CompletenessSeesCutPaddedAndForeignFiles)
{
    const std::string dir = tempDir();
    const Mesh m = meshVolume(render::testing::sphereVolume(1.0, openvdb::Vec3f(0), 0.1));
    for (const char* ext : {".ply", ".obj", ".stl"}) {
        SCOPED_TRACE(ext);
        const std::string path = dir + "/c" + ext;
        writeMesh(path, m, "tag");
        ASSERT_TRUE(isMeshFileComplete(path, "tag"));
        const std::string bytes = slurp(path);
        std::ofstream(path, std::ios::binary) << bytes.substr(0, bytes.size() - 1);
        EXPECT_FALSE(isMeshFileComplete(path, "tag")) << "cut by one byte";
        std::ofstream(path, std::ios::binary) << bytes << "x";
        EXPECT_FALSE(isMeshFileComplete(path, "tag")) << "one byte too many";
        std::ofstream(path, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
        EXPECT_FALSE(isMeshFileComplete(path, "tag")) << "cut in half";
        std::ofstream(path, std::ios::binary).close();
        EXPECT_FALSE(isMeshFileComplete(path, "tag")) << "empty";
        std::filesystem::remove(path);
        EXPECT_FALSE(isMeshFileComplete(path, "tag")) << "missing";
    }
    std::filesystem::remove_all(dir);
}

TEST(Mesh, FormatsAreNamedByTheExtension)
{
    EXPECT_EQ(meshFormatFor("a/b.PLY"), MeshFormat::Ply);
    EXPECT_EQ(meshFormatFor("b.####.obj"), MeshFormat::Obj);
    EXPECT_EQ(meshFormatFor("b.stl"), MeshFormat::Stl);
    try {
        meshFormatFor("out/m.fbx");
        ADD_FAILURE();
    } catch (const ValueError& e) {
        EXPECT_STREQ(e.what(), "cannot write 'out/m.fbx': meshes are written as .ply, .obj or .stl (got '.fbx')");
    }
    try {
        meshFormatFor("out/m");
        ADD_FAILURE();
    } catch (const ValueError& e) {
        EXPECT_STREQ(e.what(), "cannot write 'out/m': meshes are written as .ply, .obj or .stl (got no extension)");
    }
}

} // namespace
