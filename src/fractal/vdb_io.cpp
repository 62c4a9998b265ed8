// Writing and reading the fractal volume as a .vdb file (see volume.h).
//
// The grids asked for (output.grids), active-mask compression without Blosc,
// half floats for density, iterations and orbit_trap (and surface with
// volume.half_float), written by vdb_write.cpp (OpenVDB's layout, the leaf buffers
// on every core), and the frame's parameters as metadata on the file and on every
// grid (Blender and vdb_print show grid metadata). The creator string is
// "hamilton <version>": Blender rotates volumes whose creator starts with "Houdini".
//
// Why no Blosc (issue 29): on these grids it saved 26 % of the bytes (52.9 against
// 71.4 MiB at 512³, all float) for 65 % of the write's CPU time (0.38 against
// 0.13 s): the values of a narrow band are noise to LZ4 after the active mask has
// dropped the background. Half floats where they cannot be seen save more: density
// (0 to 1) is within 2^-12 of its float, iterations and orbit_trap within 2^-11 of
// their value; surface, whose zero crossing is the shape, stays float unless
// volume.half_float asks (docs/DESIGN.md §3.9).

#include "fractal/vdb_check.h"
#include "fractal/vdb_write.h"
#include "fractal/volume.h"

#include "core/scene_params.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "hamilton/version.h"

#include <openvdb/io/File.h>

#include <cmath>

namespace hamilton::fractal {

namespace {

openvdb::Vec4d toVec4(const Quatd& q) { return {q.w, q.x, q.y, q.z}; }
Quatd toQuat(const openvdb::Vec4d& v) { return {v[0], v[1], v[2], v[3]}; }

/// The frame's parameters as OpenVDB metadata.
void addMetadata(openvdb::MetaMap& m, const VdbMetadata& meta, double voxelSize)
{
    const FractalParams& f = meta.fractal;
    m.insertMeta("creator", openvdb::StringMetadata(std::string("hamilton ") + kVersion));
    m.insertMeta("c", openvdb::Vec4DMetadata(toVec4(f.c)));
    m.insertMeta("slice", openvdb::DoubleMetadata(f.slice));
    m.insertMeta("slice_left", openvdb::Vec4DMetadata(toVec4(f.sliceLeft)));
    m.insertMeta("slice_right", openvdb::Vec4DMetadata(toVec4(f.sliceRight)));
    m.insertMeta("formula", openvdb::StringMetadata(formulaNames().nameOf(int(f.formula))));
    m.insertMeta("algebra", openvdb::StringMetadata(algebraNames().nameOf(int(f.algebra))));
    if (f.formula == Formula::Zn) m.insertMeta("power", openvdb::DoubleMetadata(f.power));
    if (f.formula == Formula::Pwr)
        m.insertMeta("exponent", openvdb::Vec2DMetadata(openvdb::Vec2d(f.exponent[0], f.exponent[1])));
    m.insertMeta("surface_mode", openvdb::StringMetadata(surfaceModeNames().nameOf(int(f.surface))));
    m.insertMeta("convention", openvdb::StringMetadata(conventionNames().nameOf(int(f.convention))));
    m.insertMeta("max_iterations", openvdb::Int32Metadata(f.maxIterations));
    m.insertMeta("bailout", openvdb::DoubleMetadata(f.bailout));
    m.insertMeta("epsilon", openvdb::DoubleMetadata(f.epsilonFor(voxelSize)));
    m.insertMeta("voxel_size", openvdb::DoubleMetadata(voxelSize));
    m.insertMeta("band", openvdb::Int32Metadata(meta.volume.band));
    const Vec3d& a = meta.volume.boundsMin;
    const Vec3d& b = meta.volume.boundsMax;
    m.insertMeta("bounds_min", openvdb::Vec3DMetadata(openvdb::Vec3d(a.x, a.y, a.z)));
    m.insertMeta("bounds_max", openvdb::Vec3DMetadata(openvdb::Vec3d(b.x, b.y, b.z)));
    m.insertMeta("frame", openvdb::Int32Metadata(meta.frame));
}

/// The volume's non-empty value ranges as vec2d metadata (volume.h).
void addRanges(openvdb::MetaMap& m, const Volume& v)
{
    if (!v.iterationsRange.isEmpty())
        m.insertMeta("iterations_range",
                     openvdb::Vec2DMetadata(openvdb::Vec2d(v.iterationsRange.low, v.iterationsRange.high)));
    if (!v.orbitTrapRange.isEmpty())
        m.insertMeta("orbit_trap_range",
                     openvdb::Vec2DMetadata(openvdb::Vec2d(v.orbitTrapRange.low, v.orbitTrapRange.high)));
}

/// The range stored as `name`, empty when absent.
ValueRange readRange(const openvdb::MetaMap& m, const char* name)
{
    ValueRange r;
    openvdb::Vec2d v;
    if (const auto p = m.getMetadata<openvdb::Vec2DMetadata>(name)) {
        v = p->value();
        r.low = v[0];
        r.high = v[1];
    }
    return r;
}

template <typename MetaT, typename V>
bool readMeta(const openvdb::MetaMap& m, const char* name, V& out)
{
    const typename MetaT::ConstPtr p = m.getMetadata<MetaT>(name);
    if (!p) return false;
    out = p->value();
    return true;
}

/// The value of the enum metadata `name` of the file at `path` by `table`, or
/// `fallback` when the file has no such metadata; IoError for a name not in `table`.
template <typename E>
E readEnumMeta(const openvdb::MetaMap& m, const std::string& path, const char* name, const EnumTable& table,
               E fallback)
{
    std::string s;
    if (!readMeta<openvdb::StringMetadata>(m, name, s)) return fallback;
    const int value = table.valueOf(s);
    if (value < 0)
        throw IoError("cannot read '" + path + "': metadata " + name + ": expected one of " + table.list() +
                      ", got \"" + s + "\"");
    return E(value);
}

} // namespace

void writeVdb(const std::string& path, const Volume& volume, const VdbMetadata& metadata, unsigned gridMask)
{
    if (!volume.surface) throw IoError("cannot write '" + path + "': the volume has no surface grid");
    openvdb::initialize();
    std::vector<openvdb::FloatGrid::Ptr> grids;
    const openvdb::FloatGrid::Ptr all[] = {volume.surface, volume.density, volume.iterations, volume.orbitTrap};
    for (int i = 0; i < int(VdbGrid::Count); ++i) {
        const openvdb::FloatGrid::Ptr& g = all[i];
        if (!g || (i != int(VdbGrid::Surface) && !((gridMask >> i) & 1u))) continue;
        // A shallow copy shares the tree; metadata and the half flag stay ours.
        openvdb::FloatGrid::Ptr copy = g->copy();
        addMetadata(*copy, metadata, volume.voxelSize);
        addRanges(*copy, volume);
        copy->setSaveFloatAsHalf(i != int(VdbGrid::Surface) || metadata.volume.halfFloat);
        grids.push_back(copy);
    }
    openvdb::MetaMap fileMeta;
    addMetadata(fileMeta, metadata, volume.voxelSize);
    addRanges(fileMeta, volume);

    AtomicOutput out(path, OutputKind::Volume);
    try {
        // OpenVDB's layout, leaf buffers serialised on every core (vdb_write.cpp);
        // the active mask only (no Blosc: the file comment).
        detail::writeVdbGrids(out.temporaryPath(), grids, fileMeta, openvdb::io::COMPRESS_ACTIVE_MASK);
    } catch (const openvdb::Exception& e) {
        out.fail(e.what());
    } catch (const IoError& e) {
        out.fail(e.what());
    }
    // OpenVDB's writer does not check its stream while writing; the stream buffer
    // reports failed writes, and the descriptors are read back as well.
    std::vector<std::string> names;
    for (const openvdb::FloatGrid::Ptr& g : grids) names.push_back(g->getName());
    if (const std::optional<std::string> problem = vdbFileProblem(out.temporaryPath(), names))
        out.fail("the file written does not read back: " + *problem);
    out.commit();
}

Volume readVdb(const std::string& path)
{
    openvdb::initialize();
    // OpenVDB's File::open allocates the lengths a header, a descriptor or a
    // metadata value claims, unbounded (fuzzing found 4 GiB requests from 2 KB
    // files): the bounded walk of vdb_check.h looks at them first.
    if (const std::optional<std::string> problem = vdbFileProblem(path, {"surface"}))
        throw IoError("cannot read '" + path + "': " + *problem);
    Volume v;
    try {
        openvdb::io::File file(path);
        file.open();
        auto get = [&](const char* name) -> openvdb::FloatGrid::Ptr {
            if (!file.hasGrid(name)) return nullptr;
            openvdb::FloatGrid::Ptr g = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid(name));
            if (!g) throw IoError("cannot read '" + path + "': grid '" + name + "' is not a float grid");
            return g;
        };
        v.surface = get("surface");
        if (!v.surface) throw IoError("cannot read '" + path + "': it has no grid named 'surface'");
        v.density = get("density");
        v.iterations = get("iterations");
        v.orbitTrap = get("orbit_trap");
        file.close();
    } catch (const openvdb::Exception& e) {
        throw IoError("cannot read '" + path + "': " + e.what());
    } catch (const std::bad_alloc&) {
        // A corrupt size field (a Blosc block, a string length) that OpenVDB
        // allocates without a bound: the file is damaged, not the machine full.
        throw IoError("cannot read '" + path + "': a size in the file is beyond memory (the file is damaged)");
    }
    v.voxelSize = v.surface->voxelSize()[0];
    v.iterationsRange = readRange(*v.surface, "iterations_range");
    v.orbitTrapRange = readRange(*v.surface, "orbit_trap_range");
    openvdb::Vec3d a, b;
    if (readMeta<openvdb::Vec3DMetadata>(*v.surface, "bounds_min", a) &&
        readMeta<openvdb::Vec3DMetadata>(*v.surface, "bounds_max", b)) {
        VolumeParams p;
        p.boundsMin = {a[0], a[1], a[2]};
        p.boundsMax = {b[0], b[1], b[2]};
        p.voxelSize = v.voxelSize;
        v.indexBounds = indexBoundsFor(p);
    } else {
        v.indexBounds = v.surface->evalActiveVoxelBoundingBox();
    }
    v.stats.activeVoxels = v.surface->activeVoxelCount();
    v.stats.leafCount = v.surface->tree().leafCount();
    v.stats.memoryBytes = v.surface->memUsage() + (v.density ? v.density->memUsage() : 0) +
                          (v.iterations ? v.iterations->memUsage() : 0) +
                          (v.orbitTrap ? v.orbitTrap->memUsage() : 0);
    return v;
}

VdbMetadata readVdbMetadata(const std::string& path)
{
    openvdb::initialize();
    if (const std::optional<std::string> problem = vdbFileProblem(path, {}))
        throw IoError("cannot read '" + path + "': " + *problem);
    openvdb::MetaMap::Ptr m;
    try {
        openvdb::io::File file(path);
        file.open();
        m = file.getMetadata();
        file.close();
    } catch (const openvdb::Exception& e) {
        throw IoError("cannot read '" + path + "': " + e.what());
    } catch (const std::bad_alloc&) {
        // A corrupt size field (a Blosc block, a string length) that OpenVDB
        // allocates without a bound: the file is damaged, not the machine full.
        throw IoError("cannot read '" + path + "': a size in the file is beyond memory (the file is damaged)");
    }
    VdbMetadata meta;
    openvdb::Vec4d q;
    std::string s;
    if (!readMeta<openvdb::StringMetadata>(*m, "creator", s) || s.rfind("hamilton", 0) != 0)
        throw IoError("cannot read '" + path + "': it was not written by hamilton");
    if (readMeta<openvdb::Vec4DMetadata>(*m, "c", q)) meta.fractal.c = toQuat(q);
    if (readMeta<openvdb::Vec4DMetadata>(*m, "slice_left", q)) meta.fractal.sliceLeft = toQuat(q);
    if (readMeta<openvdb::Vec4DMetadata>(*m, "slice_right", q)) meta.fractal.sliceRight = toQuat(q);
    readMeta<openvdb::DoubleMetadata>(*m, "slice", meta.fractal.slice);
    meta.fractal.formula = readEnumMeta(*m, path, "formula", formulaNames(), meta.fractal.formula);
    meta.fractal.algebra = readEnumMeta(*m, path, "algebra", algebraNames(), meta.fractal.algebra);
    readMeta<openvdb::DoubleMetadata>(*m, "power", meta.fractal.power);
    if (openvdb::Vec2d e; readMeta<openvdb::Vec2DMetadata>(*m, "exponent", e)) {
        meta.fractal.exponent[0] = e[0];
        meta.fractal.exponent[1] = e[1];
    }
    meta.fractal.surface = readEnumMeta(*m, path, "surface_mode", surfaceModeNames(), meta.fractal.surface);
    meta.fractal.convention = readEnumMeta(*m, path, "convention", conventionNames(), meta.fractal.convention);
    readMeta<openvdb::Int32Metadata>(*m, "max_iterations", meta.fractal.maxIterations);
    readMeta<openvdb::DoubleMetadata>(*m, "bailout", meta.fractal.bailout);
    readMeta<openvdb::DoubleMetadata>(*m, "epsilon", meta.fractal.epsilon);
    readMeta<openvdb::DoubleMetadata>(*m, "voxel_size", meta.volume.voxelSize);
    readMeta<openvdb::Int32Metadata>(*m, "band", meta.volume.band);
    openvdb::Vec3d a, b;
    if (readMeta<openvdb::Vec3DMetadata>(*m, "bounds_min", a)) meta.volume.boundsMin = {a[0], a[1], a[2]};
    if (readMeta<openvdb::Vec3DMetadata>(*m, "bounds_max", b)) meta.volume.boundsMax = {b[0], b[1], b[2]};
    readMeta<openvdb::Int32Metadata>(*m, "frame", meta.frame);
    return meta;
}

} // namespace hamilton::fractal
