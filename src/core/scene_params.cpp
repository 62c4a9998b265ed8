#include "core/scene_params.h"

#include <algorithm>
#include <cmath>

namespace hamilton {

namespace {

constexpr double kBig = 1e6; ///< generous bound for coordinates and intensities

ParamValue numbers(std::vector<double> v) { return ParamValue{std::move(v), {}}; }
ParamValue vec3Value(const Vec3d& v) { return numbers({v.x, v.y, v.z}); }
ParamValue quatValue(const Quatd& q) { return numbers({q.w, q.x, q.y, q.z}); }
Vec3d toVec3(const ParamValue& v) { return {v.numbers[0], v.numbers[1], v.numbers[2]}; }
Quatd toQuat(const ParamValue& v) { return {v.numbers[0], v.numbers[1], v.numbers[2], v.numbers[3]}; }

bool always(const FrameParams&, int) { return true; }

} // namespace

// Accessor pairs for one field. `FIELD` is an expression over `p` (FrameParams) and
// `i` (the light index); each macro expands to the get and set function pointers.
#define HAMILTON_REAL(FIELD)                                                            \
    [](const FrameParams& p, int i) { (void)i; return numbers({double(FIELD)}); },      \
        [](FrameParams& p, int i, const ParamValue& v) { (void)i; FIELD = v.numbers[0]; }, always
#define HAMILTON_INT(FIELD)                                                             \
    [](const FrameParams& p, int i) { (void)i; return numbers({double(FIELD)}); },      \
        [](FrameParams& p, int i, const ParamValue& v) {                                \
            (void)i;                                                                    \
            FIELD = int(std::lround(v.numbers[0]));                                     \
        },                                                                              \
        always
#define HAMILTON_BOOL(FIELD)                                                            \
    [](const FrameParams& p, int i) { (void)i; return numbers({FIELD ? 1.0 : 0.0}); },  \
        [](FrameParams& p, int i, const ParamValue& v) { (void)i; FIELD = v.numbers[0] != 0; }, always
#define HAMILTON_VEC3(FIELD)                                                            \
    [](const FrameParams& p, int i) { (void)i; return vec3Value(FIELD); },              \
        [](FrameParams& p, int i, const ParamValue& v) { (void)i; FIELD = toVec3(v); }, always
#define HAMILTON_QUAT(FIELD)                                                            \
    [](const FrameParams& p, int i) { (void)i; return quatValue(FIELD); },              \
        [](FrameParams& p, int i, const ParamValue& v) { (void)i; FIELD = toQuat(v); }, always
#define HAMILTON_STRING(FIELD)                                                          \
    [](const FrameParams& p, int i) { (void)i; return ParamValue{{}, FIELD}; },         \
        [](FrameParams& p, int i, const ParamValue& v) { (void)i; FIELD = v.text; }, always
#define HAMILTON_ENUM(FIELD, TYPE, TABLE)                                               \
    [](const FrameParams& p, int i) {                                                   \
        (void)i;                                                                        \
        return ParamValue{{}, TABLE().nameOf(int(FIELD))};                              \
    },                                                                                  \
        [](FrameParams& p, int i, const ParamValue& v) {                                \
            (void)i;                                                                    \
            FIELD = TYPE(TABLE().valueOf(v.text));                                      \
        },                                                                              \
        always

const char* EnumTable::nameOf(int value) const
{
    for (const EnumEntry& e : entries)
        if (e.value == value) return e.name;
    return "?";
}

int EnumTable::valueOf(const std::string& name) const
{
    for (const EnumEntry& e : entries)
        if (name == e.name) return e.value;
    return -1;
}

std::string EnumTable::list() const
{
    std::string s;
    for (const EnumEntry& e : entries) {
        if (!s.empty()) s += ", ";
        s += '"';
        s += e.name;
        s += '"';
    }
    return s;
}

const EnumTable& formulaNames()
{
    // The hypercomplex functions by POV-Ray's names; "sqr" and "cube" (POV-Ray's
    // spelling of z2 and z3) come after them so that z2 and z3 are the names printed.
    static const EnumTable t{{{"z2", int(Formula::Z2)},
                              {"z3", int(Formula::Z3)},
                              {"zn", int(Formula::Zn)},
                              {"exp", int(Formula::Exp)},
                              {"reciprocal", int(Formula::Reciprocal)},
                              {"sin", int(Formula::Sin)},
                              {"asin", int(Formula::Asin)},
                              {"sinh", int(Formula::Sinh)},
                              {"asinh", int(Formula::Asinh)},
                              {"cos", int(Formula::Cos)},
                              {"acos", int(Formula::Acos)},
                              {"cosh", int(Formula::Cosh)},
                              {"acosh", int(Formula::Acosh)},
                              {"tan", int(Formula::Tan)},
                              {"atan", int(Formula::Atan)},
                              {"tanh", int(Formula::Tanh)},
                              {"atanh", int(Formula::Atanh)},
                              {"ln", int(Formula::Ln)},
                              {"pwr", int(Formula::Pwr)},
                              {"sqr", int(Formula::Z2)},
                              {"cube", int(Formula::Z3)}}};
    return t;
}
const EnumTable& algebraNames()
{
    static const EnumTable t{{{"quaternion", int(Algebra::Quaternion)}, {"hypercomplex", int(Algebra::Hypercomplex)}}};
    return t;
}
const EnumTable& conventionNames()
{
    static const EnumTable t{{{"hamilton", int(Convention::Hamilton)}, {"pov", int(Convention::Pov)}}};
    return t;
}
const EnumTable& surfaceModeNames()
{
    static const EnumTable t{{{"distance", int(SurfaceMode::Distance)}, {"escape", int(SurfaceMode::Escape)}}};
    return t;
}
const EnumTable& lightTypeNames()
{
    static const EnumTable t{{{"point", int(LightType::Point)}, {"directional", int(LightType::Directional)}}};
    return t;
}
const EnumTable& colorModeNames()
{
    static const EnumTable t{{{"flat", int(ColorMode::Flat)},
                              {"palette", int(ColorMode::Palette)},
                              {"orbit_trap", int(ColorMode::OrbitTrap)}}};
    return t;
}
const EnumTable& trapShapeNames()
{
    static const EnumTable t{{{"point", int(TrapShape::Point)}, {"plane", int(TrapShape::Plane)}}};
    return t;
}
const EnumTable& viewTransformNames()
{
    static const EnumTable t{{{"standard", int(ViewTransform::Standard)}, {"filmic", int(ViewTransform::Filmic)}}};
    return t;
}
const EnumTable& exrLayerNames()
{
    static const EnumTable t{{{"rgba", int(ExrLayer::Rgba)},
                              {"z", int(ExrLayer::Z)},
                              {"n", int(ExrLayer::N)},
                              {"p", int(ExrLayer::P)},
                              {"albedo", int(ExrLayer::Albedo)},
                              {"iterations", int(ExrLayer::Iterations)},
                              {"raw", int(ExrLayer::Raw)}}};
    return t;
}
const EnumTable& vdbGridNames()
{
    static const EnumTable t{{{"surface", int(VdbGrid::Surface)},
                              {"density", int(VdbGrid::Density)},
                              {"iterations", int(VdbGrid::Iterations)},
                              {"orbit_trap", int(VdbGrid::OrbitTrap)}}};
    return t;
}
const EnumTable& pixelFilterNames()
{
    static const EnumTable t{{{"box", int(PixelFilter::Box)}, {"blackman-harris", int(PixelFilter::BlackmanHarris)}}};
    return t;
}

std::string ParamInfo::path(int index) const
{
    if (isArrayTable()) return std::string(table) + "[" + std::to_string(index) + "]." + key;
    return std::string(table) + "." + key;
}

bool ParamInfo::isArrayTable() const { return std::string(table) == "light"; }

bool ParamInfo::isAnimatable() const
{
    switch (type) {
    case ParamType::Int:
    case ParamType::Real:
    case ParamType::Vec3:
    case ParamType::Quat:
    case ParamType::Complex:
    case ParamType::Orientation: return true;
    default: return false;
    }
}

int ParamInfo::arity() const
{
    switch (type) {
    case ParamType::Bool:
    case ParamType::Int:
    case ParamType::Real: return 1;
    case ParamType::Vec3: return 3;
    case ParamType::Quat:
    case ParamType::Orientation: return 4;
    case ParamType::Bounds: return 6;
    case ParamType::ColorList: return -1;
    case ParamType::Range:
    case ParamType::Complex: return 2;
    default: return 0;
    }
}

const std::vector<ParamInfo>& sceneParameters()
{
    using T = ParamType;
    static const std::vector<ParamInfo> params = {
        // [fractal]
        {"fractal", "c", T::Quat, "", "Julia constant c (real, i, j, k)", -kBig, kBig, nullptr, nullptr,
         HAMILTON_QUAT(p.fractal.c)},
        {"fractal", "slice", T::Real, "", "w: the fourth (k) component of every sample point", -kBig, kBig,
         nullptr, nullptr, HAMILTON_REAL(p.fractal.slice)},
        {"fractal", "slice_left", T::Orientation, "",
         "left factor l of the 4D slice rotation p4 ↦ l·p4·r (normalised)", -kBig, kBig, nullptr, nullptr,
         HAMILTON_QUAT(p.fractal.sliceLeft)},
        {"fractal", "slice_right", T::Orientation, "",
         "right factor r of the 4D slice rotation p4 ↦ l·p4·r (normalised)", -kBig, kBig, nullptr, nullptr,
         HAMILTON_QUAT(p.fractal.sliceRight)},
        {"fractal", "algebra", T::Enum, "",
         "number system of z and c: quaternion, or POV-Ray's commutative hypercomplex numbers (k² = 1)", 0, 0,
         &algebraNames(), nullptr, HAMILTON_ENUM(p.fractal.algebra, Algebra, algebraNames)},
        {"fractal", "formula", T::Enum, "",
         "iteration z ← z² + c (z2), z ← z³ + c (z3) or z ← z^n + c (zn, n = fractal.power; quaternion only); "
         "hypercomplex only: z ← f(z) + c for POV-Ray's functions exp … pwr (sqr, cube: z2, z3)",
         0, 0, &formulaNames(), nullptr, HAMILTON_ENUM(p.fractal.formula, Formula, formulaNames)},
        {"fractal", "power", T::Real, "", "n of the zn formula (real; 2 unless set); only with formula = \"zn\"",
         2, 64, nullptr, nullptr,
         [](const FrameParams& p, int) { return numbers({p.fractal.power}); },
         [](FrameParams& p, int, const ParamValue& v) { p.fractal.power = v.numbers[0]; },
         // Printed only for zn: another formula refuses it (validate.cpp).
         [](const FrameParams& p, int) { return p.fractal.formula == Formula::Zn; }},
        {"fractal", "exponent", T::Complex, "",
         "complex exponent [re, im] of the hypercomplex pwr formula (z ← z^e + c per component); only with "
         "formula = \"pwr\"",
         -kBig, kBig, nullptr, nullptr,
         [](const FrameParams& p, int) { return numbers({p.fractal.exponent[0], p.fractal.exponent[1]}); },
         [](FrameParams& p, int, const ParamValue& v) {
             p.fractal.exponent[0] = v.numbers[0];
             p.fractal.exponent[1] = v.numbers[1];
         },
         // Printed only for pwr: another formula refuses it (validate.cpp).
         [](const FrameParams& p, int) { return p.fractal.formula == Formula::Pwr; }},
        {"fractal", "max_iterations", T::Int, "",
         "iteration count N; under convention \"pov\" POV-Ray's max_iteration M (N = M − 1)", 1, 10000, nullptr,
         nullptr, HAMILTON_INT(p.fractal.maxIterations)},
        {"fractal", "bailout", T::Real, "",
         "escape radius R: |z| > R escapes; not set under convention \"pov\" (POV-Ray's: min(1 + |c|, 2) for quaternions, 4 for hypercomplex numbers)", 1,
         kBig, nullptr, nullptr,
         [](const FrameParams& p, int) { return numbers({p.fractal.bailout}); },
         [](FrameParams& p, int, const ParamValue& v) { p.fractal.bailout = v.numbers[0]; },
         // Printed only under "hamilton": "pov" refuses it (validate.cpp).
         [](const FrameParams& p, int) { return p.fractal.convention == Convention::Hamilton; }},
        {"fractal", "convention", T::Enum, "",
         "what max_iterations and bailout mean: Hamilton's (hamilton) or POV-Ray 3.7's julia_fractal (pov)", 0, 0,
         &conventionNames(), nullptr, HAMILTON_ENUM(p.fractal.convention, Convention, conventionNames)},
        {"fractal", "epsilon", T::Real, "world units", "surface offset ε; negative: half a voxel", -1, 1,
         nullptr, nullptr, HAMILTON_REAL(p.fractal.epsilon)},
        {"fractal", "surface", T::Enum, "",
         "ε-offset of the distance estimate (distance) or boundary of the non-escaping set (escape)", 0, 0,
         &surfaceModeNames(), nullptr, HAMILTON_ENUM(p.fractal.surface, SurfaceMode, surfaceModeNames)},
        // [volume]
        {"volume", "bounds", T::Bounds, "world units", "sampled box [[min x, y, z], [max x, y, z]]", -kBig,
         kBig, nullptr, nullptr,
         [](const FrameParams& p, int) {
             const VolumeParams& v = p.volume;
             return numbers({v.boundsMin.x, v.boundsMin.y, v.boundsMin.z, v.boundsMax.x, v.boundsMax.y,
                             v.boundsMax.z});
         },
         [](FrameParams& p, int, const ParamValue& v) {
             p.volume.boundsMin = {v.numbers[0], v.numbers[1], v.numbers[2]};
             p.volume.boundsMax = {v.numbers[3], v.numbers[4], v.numbers[5]};
         },
         always},
        {"volume", "voxel_size", T::Real, "world units", "edge of one voxel", 1e-6, 10, nullptr, nullptr,
         HAMILTON_REAL(p.volume.voxelSize)},
        {"volume", "band", T::Int, "voxels", "narrow-band half-width of the level set", 1, 64, nullptr,
         nullptr, HAMILTON_INT(p.volume.band)},
        {"volume", "half_float", T::Bool, "",
         "store the surface grid as half floats in .vdb files too (density, iterations, orbit_trap always are)", 0,
         1, nullptr, nullptr, HAMILTON_BOOL(p.volume.halfFloat)},
        {"volume", "memory_limit", T::Real, "GiB", "refuse builds estimated above this; 0: a fraction of RAM",
         0, kBig, nullptr, nullptr, HAMILTON_REAL(p.volume.memoryLimitGiB)},
        // [camera]
        {"camera", "position", T::Vec3, "world units", "eye point", -kBig, kBig, nullptr, nullptr,
         HAMILTON_VEC3(p.camera.position)},
        {"camera", "look_at", T::Vec3, "world units", "point at the image centre (unless orientation is given)",
         -kBig, kBig, nullptr, nullptr, HAMILTON_VEC3(p.camera.lookAt)},
        {"camera", "up", T::Vec3, "", "up direction (unless orientation is given)", -kBig, kBig, nullptr,
         nullptr, HAMILTON_VEC3(p.camera.up)},
        {"camera", "fov", T::Real, "degrees", "vertical field of view", 0.001, 179.9, nullptr, nullptr,
         HAMILTON_REAL(p.camera.fov)},
        {"camera", "orientation", T::Orientation, "",
         "camera-to-world rotation of the camera looking along +z, +y up; replaces look_at/up", -kBig, kBig,
         nullptr, nullptr, [](const FrameParams& p, int) { return quatValue(p.camera.orientation); },
         [](FrameParams& p, int, const ParamValue& v) {
             p.camera.orientation = toQuat(v);
             p.camera.hasOrientation = true;
         },
         [](const FrameParams& p, int) { return p.camera.hasOrientation; }},
        {"camera", "orbit_distance", T::Real, "world units",
         "> 0 with an orientation: camera at look_at − orbit_distance · forward (orbits look_at)", 0, kBig,
         nullptr, nullptr, HAMILTON_REAL(p.camera.orbitDistance)},
        {"camera", "aperture", T::Real, "world units", "thin-lens radius (depth of field); 0: pinhole", 0, kBig,
         nullptr, nullptr, HAMILTON_REAL(p.camera.aperture)},
        {"camera", "focus_distance", T::Real, "world units",
         "distance of the sharp plane along the view; 0: the distance from position to look_at", 0, kBig,
         nullptr, nullptr, HAMILTON_REAL(p.camera.focusDistance)},
        // [[light]]
        {"light", "type", T::Enum, "", "point or directional", 0, 0, &lightTypeNames(), nullptr,
         HAMILTON_ENUM(p.lights[size_t(i)].type, LightType, lightTypeNames)},
        {"light", "position", T::Vec3, "world units", "position of a point light", -kBig, kBig, nullptr,
         nullptr, HAMILTON_VEC3(p.lights[size_t(i)].position)},
        {"light", "direction", T::Vec3, "", "direction a directional light travels", -kBig, kBig, nullptr,
         nullptr, HAMILTON_VEC3(p.lights[size_t(i)].direction)},
        {"light", "color", T::Vec3, "linear RGB", "light color", 0, kBig, nullptr, nullptr,
         HAMILTON_VEC3(p.lights[size_t(i)].color)},
        {"light", "intensity", T::Real, "", "multiplies color", 0, kBig, nullptr, nullptr,
         HAMILTON_REAL(p.lights[size_t(i)].intensity)},
        {"light", "radius", T::Real, "world units", "point light: sphere radius (soft shadows); 0: hard", 0, kBig,
         nullptr, nullptr, HAMILTON_REAL(p.lights[size_t(i)].radius)},
        {"light", "angle", T::Real, "degrees", "directional light: apparent diameter of its disc; 0: hard", 0, 90,
         nullptr, nullptr, HAMILTON_REAL(p.lights[size_t(i)].angle)},
        // [sky]
        {"sky", "intensity", T::Real, "", "sky radiance scale; 0: off (material.ambient instead)", 0, kBig,
         nullptr, nullptr, HAMILTON_REAL(p.sky.intensity)},
        {"sky", "color", T::Vec3, "linear RGB", "sky color straight up (+y)", 0, kBig, nullptr, nullptr,
         HAMILTON_VEC3(p.sky.color)},
        {"sky", "ground", T::Vec3, "linear RGB",
         "color straight down (−y), blended linearly by the up component; absent: color", 0, kBig, nullptr,
         nullptr, [](const FrameParams& p, int) { return vec3Value(p.sky.ground); },
         [](FrameParams& p, int, const ParamValue& v) {
             p.sky.ground = toVec3(v);
             p.sky.hasGround = true;
         },
         [](const FrameParams& p, int) { return p.sky.hasGround; }},
        // [material]
        {"material", "albedo", T::Vec3, "linear RGB", "flat surface color", 0, 1, nullptr,
         "color", HAMILTON_VEC3(p.material.albedo)},
        {"material", "diffuse", T::Real, "", "Lambert weight", 0, 10, nullptr, nullptr,
         HAMILTON_REAL(p.material.diffuse)},
        {"material", "specular", T::Real, "", "Blinn-Phong highlight weight", 0, 10, nullptr, nullptr,
         HAMILTON_REAL(p.material.specular)},
        {"material", "shininess", T::Real, "", "Blinn-Phong exponent", 0, 10000, nullptr, nullptr,
         HAMILTON_REAL(p.material.shininess)},
        {"material", "ambient", T::Real, "", "ambient term weight", 0, 10, nullptr, nullptr,
         HAMILTON_REAL(p.material.ambient)},
        {"material", "color_mode", T::Enum, "",
         "flat albedo, palette over the smooth iteration count, or palette over the orbit trap distance", 0, 0,
         &colorModeNames(), nullptr, HAMILTON_ENUM(p.material.colorMode, ColorMode, colorModeNames)},
        {"material", "palette", T::ColorList, "linear RGB", "colors over the smooth iteration count", 0, kBig,
         nullptr, nullptr,
         [](const FrameParams& p, int) {
             ParamValue v;
             for (const Vec3d& c : p.material.palette) v.numbers.insert(v.numbers.end(), {c.x, c.y, c.z});
             return v;
         },
         [](FrameParams& p, int, const ParamValue& v) {
             p.material.palette.clear();
             for (size_t k = 0; k + 2 < v.numbers.size(); k += 3)
                 p.material.palette.push_back({v.numbers[k], v.numbers[k + 1], v.numbers[k + 2]});
         },
         always},
        {"material", "palette_range", T::Range, "",
         "color values [lo, hi] at the first and last color (smooth iterations, or trap distance); absent: "
         "the volume's own range",
         -kBig, kBig, nullptr, nullptr,
         [](const FrameParams& p, int) { return numbers({p.material.paletteLow, p.material.paletteHigh}); },
         [](FrameParams& p, int, const ParamValue& v) {
             p.material.paletteLow = v.numbers[0];
             p.material.paletteHigh = v.numbers[1];
             p.material.hasPaletteRange = true;
         },
         [](const FrameParams& p, int) { return p.material.hasPaletteRange; }},
        {"material", "trap_shape", T::Enum, "", "orbit trap: the distance of the orbit to a point or a plane", 0, 0,
         &trapShapeNames(), nullptr, HAMILTON_ENUM(p.material.trapShape, TrapShape, trapShapeNames)},
        {"material", "trap_point", T::Quat, "", "the trap point, or a point of the trap plane (w, x, y, z)", -kBig,
         kBig, nullptr, nullptr, HAMILTON_QUAT(p.material.trapPoint)},
        {"material", "trap_normal", T::Quat, "", "normal of the trap plane (w, x, y, z; not zero)", -kBig, kBig,
         nullptr, nullptr, HAMILTON_QUAT(p.material.trapNormal)},
        // [render]
        {"render", "width", T::Int, "pixels", "image width", 1, 65536, nullptr, nullptr,
         HAMILTON_INT(p.render.width)},
        {"render", "height", T::Int, "pixels", "image height", 1, 65536, nullptr, nullptr,
         HAMILTON_INT(p.render.height)},
        {"render", "samples", T::Int, "", "stratified samples per pixel", 1, 4096, nullptr, nullptr,
         HAMILTON_INT(p.render.samples)},
        {"render", "seed", T::Int, "", "the sampling pattern, the same for every frame (equal frames are equal pictures)",
         0, 2147483647, nullptr, nullptr, HAMILTON_INT(p.render.seed)},
        {"render", "shadows", T::Bool, "", "trace hard shadows", 0, 1, nullptr, nullptr,
         HAMILTON_BOOL(p.render.shadows)},
        {"render", "ambient_occlusion", T::Int, "rays", "ambient occlusion rays per hit; 0: off", 0, 1024,
         nullptr, nullptr, HAMILTON_INT(p.render.ambientOcclusion)},
        {"render", "ao_distance", T::Real, "world units", "ambient occlusion ray length", 0, kBig, nullptr,
         nullptr, HAMILTON_REAL(p.render.aoDistance)},
        {"render", "background", T::Vec3, "linear RGB", "background color: black is transparent (alpha 0 there), any other color opaque (alpha 1)", 0, kBig, nullptr,
         nullptr, HAMILTON_VEC3(p.render.background)},
        {"render", "refine", T::Bool, "", "refine hits with the analytic distance estimate", 0, 1, nullptr,
         nullptr, HAMILTON_BOOL(p.render.refine)},
        {"render", "shadow_samples", T::Int, "rays", "shadow rays per light and camera sample", 1, 1024, nullptr,
         nullptr, HAMILTON_INT(p.render.shadowSamples)},
        {"render", "exposure", T::Real, "stops", "the beauty (RGB) is multiplied by 2^exposure", -64, 64, nullptr,
         nullptr, HAMILTON_REAL(p.render.exposure)},
        {"render", "adaptive_threshold", T::Real, "",
         "more samples where a pixel's error or contrast to a neighbour, in display terms (the square root of "
         "luminance), exceeds this; 0: off",
         0, kBig,
         nullptr, nullptr, HAMILTON_REAL(p.render.adaptiveThreshold)},
        {"render", "max_samples", T::Int, "", "adaptive sampling cap, samples per pixel", 1, 65536, nullptr,
         nullptr, HAMILTON_INT(p.render.maxSamples)},
        {"render", "filter", T::Enum, "", "pixel filter: box (1 pixel) or blackman-harris (1.5 pixels)", 0, 0,
         &pixelFilterNames(), nullptr, HAMILTON_ENUM(p.render.filter, PixelFilter, pixelFilterNames)},
        {"render", "denoise", T::Bool, "",
         "filter the sky's and the soft lights' visibility (not the colour), guided by normals and positions; "
         "the EXR keeps the raw beauty as its raw layer",
         0, 1, nullptr, nullptr, HAMILTON_BOOL(p.render.denoise)},
        // [output]
        {"output", "image", T::String, "path", "frame pattern (# per digit or %04d; .exr, .png, .jpg, .tif, .hdr, ...), relative to the scene",
         0, 0, nullptr, nullptr, HAMILTON_STRING(p.output.image)},
        {"output", "vdb", T::String, "path", "VDB frame pattern, relative to the scene; empty: none", 0, 0,
         nullptr, nullptr, HAMILTON_STRING(p.output.vdb)},
        {"output", "grids", T::NameList, "",
         "grids of each .vdb file (surface always; orbit_trap only when material.color_mode is orbit_trap); "
         "only these are built for a volume frame",
         0, 0, &vdbGridNames(), nullptr,
         [](const FrameParams& p, int) {
             ParamValue v;
             for (int g = 0; g < int(VdbGrid::Count); ++g)
                 if (p.output.hasGrid(VdbGrid(g))) v.numbers.push_back(double(g));
             return v;
         },
         [](FrameParams& p, int, const ParamValue& v) {
             p.output.grids = 0;
             for (const double g : v.numbers) p.output.grids |= 1u << unsigned(g);
         },
         always},
        {"output", "preview", T::String, "path",
         "picture written beside every frame (PNG, JPEG, ...: the beauty in sRGB), relative to the scene; "
         "empty: none", 0, 0, nullptr, nullptr, HAMILTON_STRING(p.output.preview)},
        {"output", "preview_width", T::Int, "pixels", "preview width (height by aspect); 0: the frame's width", 0,
         65536, nullptr, nullptr, HAMILTON_INT(p.output.previewWidth)},
        {"output", "view", T::Enum, "", "view transform of 8- and 16-bit outputs: plain sRGB or a filmic tone curve",
         0, 0, &viewTransformNames(), nullptr, HAMILTON_ENUM(p.output.view, ViewTransform, viewTransformNames)},
        {"output", "layers", T::NameList, "",
         "EXR layers written, in the file's order whatever the list's (RGBA, albedo half; the others float); "
         "other formats write the beauty",
         0, 0, &exrLayerNames(), nullptr,
         [](const FrameParams& p, int) {
             ParamValue v;
             for (int l = 0; l < int(ExrLayer::Count); ++l)
                 if (p.output.hasLayer(ExrLayer(l))) v.numbers.push_back(double(l));
             return v;
         },
         [](FrameParams& p, int, const ParamValue& v) {
             p.output.layers = 0;
             for (const double l : v.numbers) p.output.layers |= 1u << unsigned(l);
         },
         always},
        {"output", "compression", T::String, "",
         "EXR compression, OpenEXR's name (none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab), zip and "
         "zips with an optional zlib level 1-9 (\"zips:1\"); the lossy pxr24, b44, b44a, dwaa, dwab only "
         "when the layers are rgba and albedo",
         0, 0, nullptr, nullptr, HAMILTON_STRING(p.output.compression)},
    };
    return params;
}

#undef HAMILTON_REAL
#undef HAMILTON_INT
#undef HAMILTON_BOOL
#undef HAMILTON_VEC3
#undef HAMILTON_QUAT
#undef HAMILTON_STRING
#undef HAMILTON_ENUM

const ParamInfo* findParameter(const std::string& table, const std::string& key)
{
    for (const ParamInfo& p : sceneParameters()) {
        if (table == p.table && (key == p.key || (p.alias && key == p.alias))) return &p;
    }
    return nullptr;
}

const std::vector<std::string>& sceneTables()
{
    static const std::vector<std::string> tables = {"fractal", "volume", "camera", "light", "sky",
                                                     "material", "render", "output"};
    return tables;
}

} // namespace hamilton
