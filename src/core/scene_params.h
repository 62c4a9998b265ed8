#pragma once
/// \file scene_params.h
/// The one declaration of every scene parameter: its table, key, type, default
/// (the value in params.h), unit, one-line doc and valid range, with accessors into
/// FrameParams. Parsing, `--set`, printing and the docs table all read this list.

#include "core/params.h"
#include "util/spelling.h"  // editDistance, nearestName ("did you mean")

#include <string>
#include <vector>

namespace hamilton {

/// The value types of scene parameters.
enum class ParamType {
    Bool,        ///< true / false
    Int,         ///< an integer
    Real,        ///< a number (integers accepted)
    Vec3,        ///< [x, y, z]
    Quat,        ///< [w, x, y, z]
    Orientation, ///< a rotation: [w, x, y, z], {axis, angle} or {euler, order}
    Bounds,      ///< [[x, y, z], [x, y, z]], min < max per axis
    String,      ///< a string (paths: relative to the scene file)
    Enum,        ///< one of the names of an EnumTable
    ColorList,   ///< [[r, g, b], ...]
    Range,       ///< [lo, hi], lo < hi
    Complex,     ///< [re, im]
    NameList     ///< ["name", ...]: distinct names of an EnumTable, at least one
};

/// A string ↔ value table of one enum, shared by the parser, the printer and messages.
struct EnumEntry {
    const char* name;
    int value;
};
struct EnumTable {
    std::vector<EnumEntry> entries;
    /// The name of `value` ("?" when absent).
    const char* nameOf(int value) const;
    /// The value named `name`, or -1.
    int valueOf(const std::string& name) const;
    /// "\"z2\", \"z3\"" for messages and docs.
    std::string list() const;
};

const EnumTable& formulaNames();
const EnumTable& conventionNames(); ///< fractal.convention: "hamilton", "pov"
const EnumTable& algebraNames();
const EnumTable& surfaceModeNames();
const EnumTable& lightTypeNames();
const EnumTable& colorModeNames();
const EnumTable& trapShapeNames();
const EnumTable& viewTransformNames();
const EnumTable& pixelFilterNames();
const EnumTable& exrLayerNames(); ///< output.layers: "rgba", "z", "n", "p", "albedo", "iterations"
const EnumTable& vdbGridNames();  ///< output.grids: "surface", "density", "iterations", "orbit_trap"

/// A parameter value as numbers (Bool: 0/1; Int, Real: 1; Vec3: 3; Quat and
/// Orientation: 4; Bounds: 6 (min then max); ColorList: 3 per color; Range: 2;
/// NameList: the values of the names, in the table's order) or text.
struct ParamValue {
    std::vector<double> numbers;
    std::string text;
    bool operator==(const ParamValue& b) const { return numbers == b.numbers && text == b.text; }
};

/// One scene parameter.
struct ParamInfo {
    const char* table;       ///< "fractal", ..., "light" (an array of tables)
    const char* key;         ///< "max_iterations"
    ParamType type;
    const char* unit;        ///< "world units", "degrees", "" when none
    const char* doc;         ///< one line
    double minimum;          ///< valid range of each component (inclusive)
    double maximum;
    const EnumTable* enums;  ///< ParamType::Enum and NameList
    const char* alias;       ///< a second accepted key, or nullptr
    /// Reads the value (index: the light for table "light", otherwise 0).
    ParamValue (*get)(const FrameParams&, int index);
    /// Writes a validated value.
    void (*set)(FrameParams&, int index, const ParamValue&);
    /// Printed by toToml (false for camera.orientation when look_at/up are used).
    bool (*isPresent)(const FrameParams&, int index);

    /// "fractal.max_iterations" or "light[0].position".
    std::string path(int index = 0) const;
    bool isArrayTable() const;
    /// Can an animation track target it (numbers that interpolate)?
    bool isAnimatable() const;
    /// How many numbers its value holds (0 for text, -1 for variable).
    int arity() const;
};

/// Every parameter, in the order of the scene file and the docs table.
const std::vector<ParamInfo>& sceneParameters();
/// The parameter `table.key` (or its alias), or nullptr.
const ParamInfo* findParameter(const std::string& table, const std::string& key);
/// The tables in order: "fractal", "volume", "camera", "light", "sky", "material", "render", "output".
const std::vector<std::string>& sceneTables();

} // namespace hamilton
