#include "mesh/mesh.h"

#include "fractal/volume.h"
#include "util/error.h"
#include "util/format.h"
#include "util/parallel.h"
#include "util/progress.h"

#include <openvdb/tools/Clip.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>

namespace hamilton::mesh {

namespace {

using Clock = std::chrono::steady_clock;


/// The unique indices of a polygon in order, consecutive repeats (and a repeat of
/// the first at the end) removed: adaptive meshing collapses some quads.
template <size_t N>
size_t uniqueCorners(const std::array<uint32_t, N>& in, uint32_t out[N])
{
    size_t n = 0;
    for (size_t i = 0; i < N; ++i)
        if (n == 0 || out[n - 1] != in[i]) out[n++] = in[i];
    while (n > 1 && out[n - 1] == out[0]) --n;
    return n;
}

Vec3f toVec(const openvdb::Vec3s& v) { return {v.x(), v.y(), v.z()}; }

/// The level set closed at the box: a set that reaches the faces of the sampled box
/// has interior values (voxels and tiles, −band·h) there, and signed flood fill may
/// carry interior tiles past it; volumeToMesh meshes sign changes at leaf voxels only,
/// so interior tiles against the background leave holes. The copy keeps the voxels
/// inside the box (tools::clip) and adds a one-voxel shell of active background
/// (+band·h) voxels just outside each face: every inside value at the face then meets
/// an outside voxel, and the surface is capped half-way, half a voxel beyond the last
/// sampled voxel centres.
openvdb::FloatGrid::Ptr closedAtBox(const openvdb::FloatGrid& grid, const openvdb::CoordBBox& box)
{
    const openvdb::math::Transform& xform = grid.transform();
    const openvdb::BBoxd world(xform.indexToWorld(box.min().asVec3d() - openvdb::Vec3d(0.5)),
                               xform.indexToWorld(box.max().asVec3d() + openvdb::Vec3d(0.5)));
    openvdb::FloatGrid::Ptr closed = openvdb::tools::clip(grid, world, true);
    const float outside = grid.background();
    const openvdb::Coord lo = box.min(), hi = box.max();
    for (int a = 0; a < 3; ++a) {
        openvdb::Coord shellLo = lo.offsetBy(-1), shellHi = hi.offsetBy(1);
        shellHi[a] = shellLo[a]; // the layer below the box on axis a
        closed->tree().fill(openvdb::CoordBBox(shellLo, shellHi), outside, true);
        shellLo[a] = shellHi[a] = hi[a] + 1; // and above it
        closed->tree().fill(openvdb::CoordBBox(shellLo, shellHi), outside, true);
    }
    return closed;
}

/// Throws ValueError for options meshVolume cannot honour, or a volume without a surface.
void checkRequest(const fractal::Volume& volume, const MeshOptions& options)
{
    if (!(options.adaptivity >= 0 && options.adaptivity <= 1))
        throw ValueError("adaptivity: expected a value in [0, 1], got " + formatNumber(options.adaptivity));
    if (!(options.scale > 0 && std::isfinite(options.scale)))
        throw ValueError("scale: expected a finite value > 0, got " + formatNumber(options.scale));
    if (!(options.fitSize >= 0 && std::isfinite(options.fitSize)))
        throw ValueError("size: expected a finite value > 0, got " + formatNumber(options.fitSize));
    if (!volume.surface) throw ValueError("the volume has no 'surface' grid");
}

/// OpenVDB's polygons of a level set, as tools::volumeToMesh gives them.
struct RawPolygons {
    std::vector<openvdb::Vec3s> points;
    std::vector<openvdb::Vec3I> triangles;
    std::vector<openvdb::Vec4I> quads;
};

/// Faces of `raw` in the mesh's orientation: reversed (OpenVDB winds them clockwise
/// seen from outside), degenerate corners dropped (a quad with a repeated corner is a
/// triangle; fewer than three distinct corners is no face). Quads first, then
/// triangles, each in OpenVDB's order. Indices still refer to raw.points.
void orientFaces(const RawPolygons& raw, Mesh& mesh)
{
    mesh.triangles.reserve(raw.triangles.size());
    mesh.quads.reserve(raw.quads.size());
    const auto addFace = [&](const uint32_t* c, size_t n) {
        if (n == 4) mesh.quads.push_back({c[3], c[2], c[1], c[0]});
        else if (n == 3) mesh.triangles.push_back({c[2], c[1], c[0]});
    };
    for (const openvdb::Vec4I& q : raw.quads) {
        uint32_t c[4];
        addFace(c, uniqueCorners<4>({q[0], q[1], q[2], q[3]}, c));
    }
    for (const openvdb::Vec3I& t : raw.triangles) {
        uint32_t c[3];
        addFace(c, uniqueCorners<3>({t[0], t[1], t[2]}, c));
    }
}

/// The points of `raw` that some face of `mesh` uses, in their order, and the faces
/// re-indexed to them: adaptive meshing leaves points no face uses.
void keepUsedPoints(const RawPolygons& raw, Mesh& mesh)
{
    std::vector<uint32_t> remap(raw.points.size(), UINT32_MAX);
    for (const auto& t : mesh.triangles) for (uint32_t i : t) remap[i] = 0;
    for (const auto& q : mesh.quads) for (uint32_t i : q) remap[i] = 0;
    uint32_t used = 0;
    for (uint32_t& r : remap) if (r == 0) r = used++;
    mesh.points.resize(used);
    for (size_t i = 0; i < raw.points.size(); ++i)
        if (remap[i] != UINT32_MAX) mesh.points[remap[i]] = toVec(raw.points[i]);
    for (auto& t : mesh.triangles) for (uint32_t& i : t) i = remap[i];
    for (auto& q : mesh.quads) for (uint32_t& i : q) i = remap[i];
}

/// body(accessor, i) for every point i of `mesh`: blocks of points in parallel, one
/// accessor of `grid` per block (each point's result depends on that point alone).
template <typename Body>
void forEachPoint(const Mesh& mesh, const openvdb::FloatGrid& grid, Body&& body)
{
    const size_t count = mesh.points.size();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 4096), [&](const tbb::blocked_range<size_t>& r) {
        const openvdb::FloatGrid::ConstAccessor accessor = grid.getConstAccessor();
        for (size_t i = r.begin(); i != r.end(); ++i) body(accessor, i);
    });
}

/// Per-point normals: the gradient of the trilinear field of `surface` by central
/// differences at ±½ voxel, in index space (the same direction in world space: the
/// transform is uniform); the zero vector where the gradient vanishes.
void gradientNormals(const openvdb::FloatGrid& surface, Mesh& mesh)
{
    mesh.normals.resize(mesh.points.size());
    const openvdb::math::Transform& xform = surface.transform();
    forEachPoint(mesh, surface, [&](const openvdb::FloatGrid::ConstAccessor& accessor, size_t i) {
        const Vec3f& p = mesh.points[i];
        const openvdb::Vec3d x = xform.worldToIndex(openvdb::Vec3d(p.x, p.y, p.z));
        using Sampler = openvdb::tools::BoxSampler;
        Vec3d g;
        for (int a = 0; a < 3; ++a) {
            openvdb::Vec3d lo = x, hi = x;
            lo[a] -= 0.5;
            hi[a] += 0.5;
            g[a] = double(Sampler::sample(accessor, hi)) - double(Sampler::sample(accessor, lo));
        }
        const double len = length(g);
        mesh.normals[i] = len > 0 ? Vec3f(g / len) : Vec3f();
    });
}

/// Where the gradient vanished (a zero normal): the area-weighted normal of the
/// adjacent faces, if their areas do not cancel.
void fillFlatNormals(Mesh& mesh)
{
    if (std::none_of(mesh.normals.begin(), mesh.normals.end(), [](const Vec3f& n) { return n == Vec3f(); }))
        return;
    const size_t count = mesh.points.size();
    std::vector<Vec3d> faceSum(count, Vec3d());
    const auto addNormal = [&](const uint32_t* c, size_t n) {
        Vec3d area;
        const Vec3d a(mesh.points[c[0]]);
        for (size_t k = 1; k + 1 < n; ++k)
            area += cross(Vec3d(mesh.points[c[k]]) - a, Vec3d(mesh.points[c[k + 1]]) - a);
        for (size_t k = 0; k < n; ++k)
            if (mesh.normals[c[k]] == Vec3f()) faceSum[c[k]] += area;
    };
    for (const auto& t : mesh.triangles) addNormal(t.data(), 3);
    for (const auto& q : mesh.quads) addNormal(q.data(), 4);
    for (size_t i = 0; i < count; ++i)
        if (mesh.normals[i] == Vec3f() && length(faceSum[i]) > 0) mesh.normals[i] = Vec3f(normalize(faceSum[i]));
}

/// The smooth escape count per point: `iterations` sampled trilinearly there.
void sampleIterations(const openvdb::FloatGrid& iterations, Mesh& mesh)
{
    mesh.iterations.resize(mesh.points.size());
    const openvdb::math::Transform& xform = iterations.transform();
    forEachPoint(mesh, iterations, [&](const openvdb::FloatGrid::ConstAccessor& accessor, size_t i) {
        const Vec3f& p = mesh.points[i];
        const openvdb::Vec3d x = xform.worldToIndex(openvdb::Vec3d(p.x, p.y, p.z));
        mesh.iterations[i] = openvdb::tools::BoxSampler::sample(accessor, x);
    });
}

/// Output units per world unit: options.scale, or, with options.fitSize, the factor
/// that makes the largest extent of the points' box fitSize (when it is not flat).
double scaleFor(const Mesh& mesh, const MeshOptions& options)
{
    double scale = options.scale;
    if (options.fitSize > 0 && !mesh.points.empty()) {
        Vec3f lo = mesh.points[0], hi = lo;
        for (const Vec3f& p : mesh.points)
            for (int a = 0; a < 3; ++a) {
                lo[a] = std::min(lo[a], p[a]);
                hi[a] = std::max(hi[a], p[a]);
            }
        const double extent = std::max({double(hi.x) - lo.x, double(hi.y) - lo.y, double(hi.z) - lo.z});
        if (extent > 0) scale = options.fitSize / extent;
    }
    return scale;
}

/// Scales the points by `scale` (a positive factor keeps the orientation and the
/// normals, so it comes last).
void applyScale(double scale, Mesh& mesh)
{
    mesh.scale = scale;
    if (scale != 1)
        for (Vec3f& p : mesh.points) p = Vec3f(Vec3d(p) * scale);
}

} // namespace

Mesh meshVolume(const fractal::Volume& volume, const MeshOptions& options, MeshTimes* times)
{
    checkRequest(volume, options);

    // Polygons of the level set, capped where the set reaches the sampled box.
    Clock::time_point start = Clock::now();
    const bool cut = !volume.indexBounds.empty() && !fractal::cutFaces(volume).empty();
    const openvdb::FloatGrid::Ptr closed = cut ? closedAtBox(*volume.surface, volume.indexBounds) : nullptr;
    const openvdb::FloatGrid& surface = cut ? *closed : *volume.surface;
    RawPolygons raw;
    openvdb::tools::volumeToMesh(surface, raw.points, raw.triangles, raw.quads, 0.0, options.adaptivity);
    if (times) times->mesh = secondsSince(start);
    start = Clock::now();

    Mesh mesh;
    orientFaces(raw, mesh);
    keepUsedPoints(raw, mesh);
    if (options.normals) {
        gradientNormals(surface, mesh);
        fillFlatNormals(mesh);
    }
    if (options.iterations && volume.iterations) sampleIterations(*volume.iterations, mesh);
    applyScale(scaleFor(mesh, options), mesh);
    if (times) times->attributes = secondsSince(start);
    return mesh;
}

MeshStats meshStats(const Mesh& mesh)
{
    MeshStats s;
    s.points = mesh.points.size();
    s.triangles = mesh.triangles.size();
    s.quads = mesh.quads.size();
    // Each undirected edge (lo, hi): the number of faces on it and the sum of the
    // directions they traverse it in (+1 lo→hi, −1 hi→lo); an oriented manifold
    // edge has two faces and direction sum 0.
    struct EdgeUse {
        int faces = 0, direction = 0;
    };
    std::unordered_map<uint64_t, EdgeUse> edges;
    edges.reserve(2 * (s.triangles * 3 + s.quads * 4) / 2 + 1);
    const auto addFace = [&](const uint32_t* c, size_t n) {
        for (size_t k = 0; k < n; ++k) {
            const uint32_t a = c[k], b = c[(k + 1) % n];
            const uint64_t key = (uint64_t(std::min(a, b)) << 32) | std::max(a, b);
            EdgeUse& e = edges[key];
            ++e.faces;
            e.direction += a < b ? 1 : -1;
        }
        const Vec3d p0(mesh.points[c[0]]);
        for (size_t k = 1; k + 1 < n; ++k)
            s.signedVolume += dot(p0, cross(Vec3d(mesh.points[c[k]]), Vec3d(mesh.points[c[k + 1]]))) / 6;
    };
    for (const auto& t : mesh.triangles) addFace(t.data(), 3);
    for (const auto& q : mesh.quads) addFace(q.data(), 4);
    s.edges = edges.size();
    for (const auto& [key, e] : edges) {
        (void)key;
        if (e.faces == 1) ++s.boundaryEdges;
        else if (e.faces > 2) ++s.nonManifoldEdges;
        else if (e.direction != 0) ++s.misorientedEdges;
    }
    if (!mesh.points.empty()) {
        s.boundsMin = s.boundsMax = Vec3d(mesh.points[0]);
        for (const Vec3f& p : mesh.points)
            for (int a = 0; a < 3; ++a) {
                s.boundsMin[a] = std::min(s.boundsMin[a], double(p[a]));
                s.boundsMax[a] = std::max(s.boundsMax[a], double(p[a]));
            }
    }
    return s;
}

std::ostream& operator<<(std::ostream& os, const MeshStats& s)
{
    return os << s.points << " points, " << s.triangles << " triangles, " << s.quads << " quads, " << s.edges
              << " edges (" << s.boundaryEdges << " boundary, " << s.nonManifoldEdges << " non-manifold, "
              << s.misorientedEdges << " misoriented), signed volume " << s.signedVolume;
}

} // namespace hamilton::mesh
