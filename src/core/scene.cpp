// The scene loader: TOML (toml++) → Scene, driven by the declarations of
// scene_params.cpp, with `--set` overrides and exact, located error messages.

#include "core/scene.h"

#include "core/rotation.h"
#include "core/scene_params.h"
#include "core/validate.h"
#include "util/format.h"
#include "util/frames.h"
#include "util/printable.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace hamilton {

namespace {

/// Where values come from, for messages: a file (with line:col) or a --set override.
struct Origin {
    std::string file;        ///< scene file name, or "--set KEY=VALUE"
    bool hasPositions = true;

    SourceLocation at(const toml::source_region& region) const
    {
        if (!hasPositions) return {file, 0, 0};
        return {file, int(region.begin.line), int(region.begin.column)};
    }
};

[[noreturn]] void fail(const Origin& origin, const toml::source_region& region, const std::string& message)
{
    throw SceneError(origin.at(region), message);
}

/// "a string", "an integer", ... for type errors.
std::string describe(const toml::node& node)
{
    switch (node.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a floating-point number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date or time";
    }
}

std::string expectedType(ParamType type)
{
    switch (type) {
    case ParamType::Bool: return "a boolean";
    case ParamType::Int: return "an integer";
    case ParamType::Real: return "a number";
    case ParamType::Vec3: return "an array of 3 numbers";
    case ParamType::Complex: return "an array of 2 numbers [re, im]";
    case ParamType::Quat: return "an array of 4 numbers [w, x, y, z]";
    case ParamType::Orientation:
        return "a rotation: [w, x, y, z], { axis = [x, y, z], angle = degrees } or { euler = [a, b, c], order = "
               "\"xyz\" }";
    case ParamType::Bounds: return "two corners [[x, y, z], [x, y, z]]";
    case ParamType::String:
    case ParamType::Enum: return "a string";
    case ParamType::ColorList: return "an array of [r, g, b] colors";
    case ParamType::Range: return "an array of 2 numbers [lo, hi]";
    case ParamType::NameList: return "an array of names";
    }
    return "?";
}

[[noreturn]] void failType(const Origin& origin, const toml::node& node, const std::string& path,
                           const std::string& expected)
{
    fail(origin, node.source(), path + ": expected " + expected + ", got " + describe(node));
}

/// A bound of a range as a message prints it: integers without a decimal point.
/// Only a double inside the range of long long is converted to one (casting
/// 2^63 or more is undefined behaviour); any other prints as a real.
std::string numberText(double value, bool isInteger)
{
    const bool fits = value >= -9223372036854775808.0 && value < 9223372036854775808.0;
    return isInteger && fits ? std::to_string(static_cast<long long>(value)) : formatReal(value);
}

/// The number `node` holds as the scene wrote it: an integer's own digits (a double
/// holds only 53 bits of an int64: 9223372036854775807 would read as 2^63).
std::string writtenText(const toml::node& node, double value)
{
    if (auto i = node.as_integer()) return std::to_string(i->get());
    return formatReal(value);
}

/// A finite number (integer or float) within [lo, hi].
double readNumber(const Origin& origin, const toml::node& node, const std::string& path, double lo, double hi,
                  const std::string& expected = "a number")
{
    double value = 0;
    if (auto i = node.as_integer()) value = double(i->get());
    else if (auto f = node.as_floating_point()) value = f->get();
    else failType(origin, node, path, expected);
    if (!std::isfinite(value)) fail(origin, node.source(), path + ": expected a finite number, got " + formatReal(value));
    if (value < lo || value > hi) {
        const bool isInteger = node.is_integer() && lo == std::floor(lo) && hi == std::floor(hi);
        fail(origin, node.source(),
             path + ": expected a value in [" + numberText(lo, isInteger) + ", " + numberText(hi, isInteger) +
                 "], got " + writtenText(node, value));
    }
    return value;
}

std::vector<double> readNumbers(const Origin& origin, const toml::node& node, const std::string& path, size_t count,
                                double lo, double hi, const std::string& expected)
{
    const toml::array* array = node.as_array();
    if (!array) failType(origin, node, path, expected);
    if (array->size() != count)
        fail(origin, node.source(),
             path + ": expected " + expected + ", got " + std::to_string(array->size()) + " elements");
    std::vector<double> out;
    for (const toml::node& element : *array) out.push_back(readNumber(origin, element, path, lo, hi, expected));
    return out;
}

/// A table's keys checked against `allowed` (unknown → error with a hint).
void checkKeys(const Origin& origin, const toml::table& table, const std::vector<std::string>& allowed,
               const std::string& where)
{
    for (auto&& [key, value] : table) {
        const std::string name(key.str());
        if (std::find(allowed.begin(), allowed.end(), name) != allowed.end()) continue;
        std::string message = "unknown key '" + name + "' in " + where;
        const std::string hint = nearestName(name, allowed);
        if (!hint.empty()) message += "; did you mean '" + hint + "'?";
        fail(origin, key.source(), message);
    }
}

const toml::node& required(const Origin& origin, const toml::table& table, const char* key, const std::string& path)
{
    const toml::node* node = table.get(key);
    if (!node) fail(origin, table.source(), path + ": missing '" + key + "'");
    return *node;
}

/// A rotation as read from the scene: its quaternion and how it was written.
struct ParsedRotation {
    Quatd q;
    Key form; ///< form, axis, angleDegrees, eulerDegrees, order filled
};

ParsedRotation readRotation(const Origin& origin, const toml::node& node, const std::string& path)
{
    const std::string expected = expectedType(ParamType::Orientation);
    ParsedRotation r;
    if (node.is_array()) {
        const std::vector<double> n = readNumbers(origin, node, path, 4, -1e6, 1e6, expected);
        r.q = {n[0], n[1], n[2], n[3]};
        if (r.q.isZero()) fail(origin, node.source(), path + ": expected a non-zero quaternion, got [0, 0, 0, 0]");
        r.form.form = KeyForm::Plain;
        return r;
    }
    const toml::table* table = node.as_table();
    if (!table) failType(origin, node, path, expected);
    checkKeys(origin, *table, {"axis", "angle", "euler", "order"}, path);
    if (table->contains("axis") || table->contains("angle")) {
        if (table->contains("euler") || table->contains("order"))
            fail(origin, node.source(), path + ": give either { axis, angle } or { euler, order }, not both");
        const std::vector<double> a =
            readNumbers(origin, required(origin, *table, "axis", path), path + ".axis", 3, -1e6, 1e6,
                        "an array of 3 numbers");
        r.form.axis = {a[0], a[1], a[2]};
        if (r.form.axis == Vec3d(0, 0, 0))
            fail(origin, (*table)["axis"].node()->source(), path + ".axis: expected a non-zero axis, got [0, 0, 0]");
        r.form.angleDegrees = readNumber(origin, required(origin, *table, "angle", path), path + ".angle", -1e6, 1e6);
        r.form.form = KeyForm::AxisAngle;
        r.q = quatFromAxisAngle(r.form.axis, radians(r.form.angleDegrees));
        return r;
    }
    const std::vector<double> e = readNumbers(origin, required(origin, *table, "euler", path), path + ".euler", 3,
                                              -1e6, 1e6, "an array of 3 numbers (degrees)");
    r.form.eulerDegrees = {e[0], e[1], e[2]};
    if (const toml::node* order = table->get("order")) {
        auto s = order->value<std::string>();
        if (!order->is_string()) failType(origin, *order, path + ".order", "a string");
        try {
            parseEulerOrder(*s);
        } catch (const ValueError& error) {
            fail(origin, order->source(), path + ".order: " + error.what());
        }
        r.form.order = *s;
    }
    r.form.form = KeyForm::Euler;
    r.q = quatFromEuler(Vec3d(radians(e[0]), radians(e[1]), radians(e[2])), parseEulerOrder(r.form.order),
                        EulerFrame::Intrinsic);
    return r;
}

/// Reads one parameter value, with the parameter's type and range.
ParamValue readValue(const Origin& origin, const ParamInfo& info, const toml::node& node, const std::string& path)
{
    const std::string expected = expectedType(info.type);
    ParamValue v;
    switch (info.type) {
    case ParamType::Bool:
        if (auto b = node.as_boolean()) v.numbers = {b->get() ? 1.0 : 0.0};
        else failType(origin, node, path, expected);
        break;
    case ParamType::Int:
        if (!node.is_integer()) failType(origin, node, path, expected);
        v.numbers = {readNumber(origin, node, path, info.minimum, info.maximum)};
        break;
    case ParamType::Real: v.numbers = {readNumber(origin, node, path, info.minimum, info.maximum)}; break;
    case ParamType::Vec3: v.numbers = readNumbers(origin, node, path, 3, info.minimum, info.maximum, expected); break;
    case ParamType::Complex:
        v.numbers = readNumbers(origin, node, path, 2, info.minimum, info.maximum, expected);
        break;
    case ParamType::Quat: v.numbers = readNumbers(origin, node, path, 4, info.minimum, info.maximum, expected); break;
    case ParamType::Orientation: {
        const Quatd q = readRotation(origin, node, path).q;
        v.numbers = {q.w, q.x, q.y, q.z};
        break;
    }
    case ParamType::Bounds: {
        const toml::array* array = node.as_array();
        if (!array || array->size() != 2) failType(origin, node, path, expected);
        for (const toml::node& corner : *array) {
            const std::vector<double> c = readNumbers(origin, corner, path, 3, info.minimum, info.maximum, expected);
            v.numbers.insert(v.numbers.end(), c.begin(), c.end());
        }
        for (int axis = 0; axis < 3; ++axis) {
            if (!(v.numbers[size_t(axis)] < v.numbers[size_t(axis) + 3]))
                fail(origin, node.source(),
                     path + ": expected min < max on every axis, got " + formatReal(v.numbers[size_t(axis)]) +
                         " >= " + formatReal(v.numbers[size_t(axis) + 3]) + " on " + "xyz"[axis]);
        }
        break;
    }
    case ParamType::String:
        if (auto s = node.as_string()) v.text = s->get();
        else failType(origin, node, path, expected);
        break;
    case ParamType::Enum: {
        auto s = node.as_string();
        if (!s) failType(origin, node, path, "one of " + info.enums->list());
        if (info.enums->valueOf(s->get()) < 0) {
            std::string message = path + ": expected one of " + info.enums->list() + ", got \"" + s->get() + "\"";
            std::vector<std::string> names;
            for (const EnumEntry& e : info.enums->entries) names.push_back(e.name);
            const std::string hint = nearestName(s->get(), names);
            if (!hint.empty()) message += "; did you mean \"" + hint + "\"?";
            fail(origin, node.source(), message);
        }
        v.text = s->get();
        break;
    }
    case ParamType::ColorList: {
        const toml::array* array = node.as_array();
        if (!array) failType(origin, node, path, expected);
        for (const toml::node& color : *array) {
            const std::vector<double> c = readNumbers(origin, color, path, 3, info.minimum, info.maximum, expected);
            v.numbers.insert(v.numbers.end(), c.begin(), c.end());
        }
        break;
    }
    case ParamType::NameList: {
        // Distinct names of the table, at least one; the values in the table's order.
        const toml::array* array = node.as_array();
        if (!array) failType(origin, node, path, "an array of names from " + info.enums->list());
        if (array->empty())
            fail(origin, node.source(), path + ": expected at least one of " + info.enums->list() + ", got []");
        std::vector<std::string> names;
        for (const EnumEntry& e : info.enums->entries) names.push_back(e.name);
        std::vector<bool> seen(names.size(), false);
        for (const toml::node& element : *array) {
            auto s = element.as_string();
            if (!s) failType(origin, element, path, "a name from " + info.enums->list());
            const int value = info.enums->valueOf(s->get());
            if (value < 0) {
                std::string message =
                    path + ": unknown name \"" + s->get() + "\", expected one of " + info.enums->list();
                const std::string hint = nearestName(s->get(), names);
                if (!hint.empty()) message += "; did you mean \"" + hint + "\"?";
                fail(origin, element.source(), message);
            }
            size_t k = 0;
            while (info.enums->entries[k].value != value) ++k;
            if (seen[k]) fail(origin, element.source(), path + ": \"" + s->get() + "\" is listed twice");
            seen[k] = true;
        }
        for (size_t k = 0; k < names.size(); ++k)
            if (seen[k]) v.numbers.push_back(double(info.enums->entries[k].value));
        break;
    }
    case ParamType::Range:
        v.numbers = readNumbers(origin, node, path, 2, info.minimum, info.maximum, expected);
        if (!(v.numbers[0] < v.numbers[1]))
            fail(origin, node.source(),
                 path + ": expected lo < hi, got [" + formatReal(v.numbers[0]) + ", " + formatReal(v.numbers[1]) +
                     "]");
        break;
    }
    return v;
}

std::vector<std::string> keysOf(const std::string& table)
{
    std::vector<std::string> keys;
    for (const ParamInfo& p : sceneParameters()) {
        if (table != p.table) continue;
        keys.push_back(p.key);
        if (p.alias) keys.push_back(p.alias);
    }
    return keys;
}

void readTable(const Origin& origin, const toml::table& table, const std::string& name, int index, Scene& scene)
{
    FrameParams& out = scene.base;
    const std::string where = name == "light" ? "[[light]]" : "[" + name + "]";
    checkKeys(origin, table, keysOf(name), where);
    for (const ParamInfo& info : sceneParameters()) {
        if (name != info.table) continue;
        const toml::node* node = table.get(info.key);
        if (!node && info.alias) node = table.get(info.alias);
        if (!node) continue;
        info.set(out, index, readValue(origin, info, *node, info.path(index)));
        scene.locations[info.path(index)] = origin.at(node->source());
    }
}

// ---------------------------------------------------------------------------------
// Parameter paths: "fractal.slice", "light[0].position", "animation.track[1].order"

struct ParamPath {
    std::string table;
    int index = -1; ///< [N], or -1 when absent
    std::string key;
    std::string subkey; ///< the key after animation.track[N].
};

bool parsePath(const std::string& text, ParamPath& out)
{
    const size_t dot = text.find('.');
    if (dot == std::string::npos || dot == 0) return false;
    std::string head = text.substr(0, dot);
    out.key = text.substr(dot + 1);
    const size_t bracket = head.find('[');
    if (bracket != std::string::npos) {
        if (head.back() != ']') return false;
        const std::string number = head.substr(bracket + 1, head.size() - bracket - 2);
        if (number.empty() || number.size() > 6 || number.find_first_not_of("0123456789") != std::string::npos)
            return false;
        out.index = std::stoi(number);
        head = head.substr(0, bracket);
    }
    out.table = head;
    if (out.table == "animation") {
        // animation.frames, animation.fps, animation.track[N].interpolation
        const size_t trackBracket = out.key.find('[');
        if (trackBracket != std::string::npos) {
            const size_t close = out.key.find("].");
            if (close == std::string::npos || out.key.substr(0, trackBracket) != "track") return false;
            const std::string number = out.key.substr(trackBracket + 1, close - trackBracket - 1);
            if (number.empty() || number.find_first_not_of("0123456789") != std::string::npos) return false;
            out.index = std::stoi(number);
            out.subkey = out.key.substr(close + 2);
            out.key = "track";
        }
    }
    return !out.key.empty() && out.key.find('.') == std::string::npos;
}

/// "unknown table [x]" with a hint.
[[noreturn]] void failTable(const Origin& origin, const toml::source_region& region, const std::string& name)
{
    std::vector<std::string> tables = sceneTables();
    tables.push_back("animation");
    std::string message = "unknown table [" + name + "]";
    const std::string hint = nearestName(name, tables);
    if (!hint.empty()) message += "; did you mean [" + hint + "]?";
    fail(origin, region, message);
}

// ---------------------------------------------------------------------------------
// Animation

/// A track as read, before its target is resolved against the final light count.
struct PendingTrack {
    Track track;
    std::string interpolationName;   ///< as written ("" when absent)
    Origin origin;
    toml::source_region targetRegion, interpolationRegion;
    const ParamInfo* param = nullptr;
    int index = 0;
};

struct Loader {
    Scene scene;
    std::vector<PendingTrack> pending;

    void readAnimation(const Origin& origin, const toml::table& table);
    void readTrack(const Origin& origin, const toml::table& table, int number);
    void readKeys(PendingTrack& t, const toml::node& node, const std::string& path);
    void resolveTracks();
    void applyOverride(const std::string& text);
};

const std::vector<std::string> kAnimationKeys = {"frames", "fps", "track"};
const std::vector<std::string> kTrackKeys = {"target", "interpolation", "order", "keys"};
const std::vector<std::string> kKeyKeys = {"frame", "value"};

void readFrames(const Origin& origin, const toml::node& node, Animation& animation)
{
    const std::string expected = "[first, last] frame numbers";
    const std::vector<double> f = readNumbers(origin, node, "animation.frames", 2, -1e9, 1e9, expected);
    for (const toml::node& element : *node.as_array())
        if (!element.is_integer()) failType(origin, element, "animation.frames", "integer frame numbers");
    if (f[0] > f[1])
        fail(origin, node.source(),
             "animation.frames: expected first <= last, got [" + std::to_string(int(f[0])) + ", " +
                 std::to_string(int(f[1])) + "]");
    // The cap of frame lists applies to the scene's own range: validation evaluates
    // every frame, and defaultFrames lists them (issue 28: [1, 1000000000] hung
    // `check` and `render --frames 1`).
    const long long count = static_cast<long long>(f[1]) - static_cast<long long>(f[0]) + 1;
    if (count > kMaxFrameListSize)
        fail(origin, node.source(),
             "animation.frames: [" + std::to_string(int(f[0])) + ", " + std::to_string(int(f[1])) + "] spans " +
                 std::to_string(count) + " frames, more than " + std::to_string(kMaxFrameListSize) +
                 " (the most one command renders); split the animation into several scenes");
    animation.firstFrame = int(f[0]);
    animation.lastFrame = int(f[1]);
}

void Loader::readAnimation(const Origin& origin, const toml::table& table)
{
    checkKeys(origin, table, kAnimationKeys, "[animation]");
    Animation& animation = scene.animation;
    animation.isAnimated = true;
    bool hasFrames = false;
    if (const toml::node* frames = table.get("frames")) {
        readFrames(origin, *frames, animation);
        hasFrames = true;
    }
    if (const toml::node* fps = table.get("fps")) animation.fps = readNumber(origin, *fps, "animation.fps", 0.001, 1000);
    if (const toml::node* tracks = table.get("track")) {
        const toml::array* array = tracks->as_array();
        if (!array || !array->is_array_of_tables())
            failType(origin, *tracks, "animation.track", "an array of tables [[animation.track]]");
        int number = 0;
        for (const toml::node& t : *array) readTrack(origin, *t.as_table(), number++);
    }
    if (!hasFrames && !pending.empty()) {
        // The keyed range.
        int lo = pending.front().track.keys.front().frame, hi = lo;
        for (const PendingTrack& t : pending) {
            lo = std::min(lo, t.track.keys.front().frame);
            hi = std::max(hi, t.track.keys.back().frame);
        }
        animation.firstFrame = lo;
        animation.lastFrame = hi;
    }
}

void Loader::readTrack(const Origin& origin, const toml::table& table, int number)
{
    const std::string path = "animation.track[" + std::to_string(number) + "]";
    checkKeys(origin, table, kTrackKeys, path);
    PendingTrack t;
    t.origin = origin;
    t.track.where = origin.at(table.source());
    const toml::node& target = required(origin, table, "target", path);
    if (!target.is_string()) failType(origin, target, path + ".target", "a parameter path such as \"fractal.slice\"");
    t.track.target = *target.value<std::string>();
    t.targetRegion = target.source();

    ParamPath p;
    if (!parsePath(t.track.target, p) || p.table == "animation")
        fail(origin, target.source(), path + ".target: expected a parameter path such as \"fractal.slice\", got \"" +
                                          t.track.target + "\"");
    if (std::find(sceneTables().begin(), sceneTables().end(), p.table) == sceneTables().end()) {
        std::string message = path + ".target: unknown table '" + p.table + "'";
        const std::string hint = nearestName(p.table, sceneTables());
        if (!hint.empty()) message += "; did you mean '" + hint + "'?";
        fail(origin, target.source(), message);
    }
    if ((p.table == "light") != (p.index >= 0))
        fail(origin, target.source(),
             path + ".target: " + (p.table == "light" ? "lights are named light[N], got \"" : "only lights take [N], got \"") +
                 t.track.target + "\"");
    t.param = findParameter(p.table, p.key);
    if (!t.param) {
        std::string message = path + ".target: unknown parameter '" + p.key + "' in [" + p.table + "]";
        const std::string hint = nearestName(p.key, keysOf(p.table));
        if (!hint.empty()) message += "; did you mean '" + hint + "'?";
        fail(origin, target.source(), message);
    }
    if (!t.param->isAnimatable())
        fail(origin, target.source(),
             path + ".target: " + t.param->path(std::max(p.index, 0)) +
                 " cannot be animated (only numbers, vectors and quaternions can)");
    t.index = std::max(p.index, 0);
    t.track.target = t.param->path(t.index); // canonical spelling (albedo for color)
    t.track.isOrientation = t.param->type == ParamType::Orientation;
    t.track.interpolation = t.track.isOrientation ? Interpolation::Slerp : Interpolation::Linear;

    if (const toml::node* mode = table.get("interpolation")) {
        if (!mode->is_string()) failType(origin, *mode, path + ".interpolation", "a string");
        t.interpolationName = *mode->value<std::string>();
        t.interpolationRegion = mode->source();
    }
    if (const toml::node* order = table.get("order")) {
        if (!order->is_string()) failType(origin, *order, path + ".order", "a string");
        try {
            parseEulerOrder(*order->value<std::string>());
        } catch (const ValueError& error) {
            fail(origin, order->source(), path + ".order: " + error.what());
        }
        t.track.order = *order->value<std::string>();
    }
    readKeys(t, required(origin, table, "keys", path), path + ".keys");
    pending.push_back(std::move(t));
}

void Loader::readKeys(PendingTrack& t, const toml::node& node, const std::string& path)
{
    const Origin& origin = t.origin;
    const toml::array* keys = node.as_array();
    if (!keys || keys->empty() || !keys->is_array_of_tables())
        failType(origin, node, path, "a non-empty array of { frame = N, value = ... }");
    int number = 0;
    for (const toml::node& k : *keys) {
        const std::string keyPath = path + "[" + std::to_string(number++) + "]";
        const toml::table& table = *k.as_table();
        checkKeys(origin, table, kKeyKeys, keyPath);
        const toml::node& frame = required(origin, table, "frame", keyPath);
        if (!frame.is_integer()) failType(origin, frame, keyPath + ".frame", "an integer");
        Key key;
        key.frame = int(readNumber(origin, frame, keyPath + ".frame", -1e9, 1e9));
        const toml::node& value = required(origin, table, "value", keyPath);
        if (t.track.isOrientation) {
            const ParsedRotation r = readRotation(origin, value, keyPath + ".value");
            key.form = r.form.form;
            key.axis = r.form.axis;
            key.angleDegrees = r.form.angleDegrees;
            key.eulerDegrees = r.form.eulerDegrees;
            key.order = r.form.order;
            key.value = {r.q.w, r.q.x, r.q.y, r.q.z};
        } else {
            key.value = readValue(origin, *t.param, value, keyPath + ".value").numbers;
        }
        for (const Key& other : t.track.keys) {
            if (other.frame == key.frame)
                fail(origin, frame.source(), keyPath + ".frame: a second key at frame " + std::to_string(key.frame));
        }
        t.track.keys.push_back(std::move(key));
    }
    std::stable_sort(t.track.keys.begin(), t.track.keys.end(),
                     [](const Key& a, const Key& b) { return a.frame < b.frame; });
}

void Loader::resolveTracks()
{
    int number = 0;
    for (PendingTrack& t : pending) {
        const std::string path = "animation.track[" + std::to_string(number++) + "]";
        if (t.param->isArrayTable() && t.index >= int(scene.base.lights.size()))
            fail(t.origin, t.targetRegion,
                 path + ".target: " + t.track.target + " does not exist (the scene has " +
                     countOf((long long)scene.base.lights.size(), "light") + ")");
        if (!t.interpolationName.empty()) {
            const InterpolationInfo* found = nullptr;
            std::vector<std::string> allowed;
            std::string list;
            for (const InterpolationInfo& info : interpolationTable()) {
                if (!(t.track.isOrientation ? info.orientation : info.numeric)) continue;
                allowed.push_back(info.name);
                list += std::string(list.empty() ? "" : ", ") + "\"" + info.name + "\"";
                if (t.interpolationName == info.name) found = &info;
            }
            if (!found) {
                std::string message = path + ".interpolation: expected one of " + list + " for " +
                                      (t.track.isOrientation ? "an orientation" : "a numeric") + " track, got \"" +
                                      t.interpolationName + "\"";
                const std::string hint = nearestName(t.interpolationName, allowed);
                if (!hint.empty()) message += "; did you mean \"" + hint + "\"?";
                fail(t.origin, t.interpolationRegion, message);
            }
            t.track.interpolation = found->mode;
        }
        scene.animation.tracks.push_back(t.track);
    }
}

// ---------------------------------------------------------------------------------
// Overrides

/// The origin of an override's location names it: "--set KEY=VALUE".
constexpr const char* kOverrideOrigin = "--set ";

void Loader::applyOverride(const std::string& text)
{
    const Origin origin{kOverrideOrigin + text, false};
    const toml::source_region none{};
    const size_t equals = text.find('=');
    if (equals == std::string::npos || equals == 0)
        fail(origin, none, "expected key=value, such as fractal.slice=0.25");
    const std::string keyText = text.substr(0, equals);
    const std::string valueText = text.substr(equals + 1);
    ParamPath p;
    if (!parsePath(keyText, p))
        fail(origin, none, "expected a parameter path such as fractal.slice or light[0].position, got '" + keyText + "'");

    // The value as a TOML value; a bare word that is not TOML is taken as a string.
    toml::table document;
    try {
        document = toml::parse("value = " + valueText, origin.file);
    } catch (const toml::parse_error&) {
        toml::table bare;
        bare.insert("value", valueText);
        document = std::move(bare);
    }
    const toml::node& value = *document.get("value");

    if (p.table == "animation") {
        Animation& animation = scene.animation;
        if (p.key == "frames" && p.index < 0) {
            readFrames(origin, value, animation);
            animation.isAnimated = true;
        } else if (p.key == "fps" && p.index < 0) {
            animation.fps = readNumber(origin, value, "animation.fps", 0.001, 1000);
        } else if (p.key == "track") {
            if (p.index >= int(pending.size()))
                fail(origin, none,
                     "animation.track[" + std::to_string(p.index) + "] does not exist (the scene has " +
                         std::to_string(pending.size()) + " tracks)");
            PendingTrack& t = pending[size_t(p.index)];
            const std::string path = "animation.track[" + std::to_string(p.index) + "]";
            if (p.subkey == "interpolation") {
                if (!value.is_string()) failType(origin, value, path + ".interpolation", "a string");
                t.interpolationName = *value.value<std::string>();
                t.origin = origin;
            } else if (p.subkey == "order") {
                if (!value.is_string()) failType(origin, value, path + ".order", "a string");
                try {
                    parseEulerOrder(*value.value<std::string>());
                } catch (const ValueError& error) {
                    fail(origin, none, path + ".order: " + error.what());
                }
                t.track.order = *value.value<std::string>();
            } else {
                fail(origin, none,
                     "only the interpolation and order of a track can be set, got '" + p.subkey + "'");
            }
        } else {
            std::string message = "unknown key '" + p.key + "' in [animation]";
            const std::string hint = nearestName(p.key, {"frames", "fps"});
            if (!hint.empty()) message += "; did you mean '" + hint + "'?";
            fail(origin, none, message);
        }
        return;
    }
    if (std::find(sceneTables().begin(), sceneTables().end(), p.table) == sceneTables().end())
        failTable(origin, none, p.table);
    const bool isLight = p.table == "light";
    if (isLight != (p.index >= 0))
        fail(origin, none, isLight ? "lights are named light[N], such as light[0].position"
                                   : "only lights take an index [N]");
    const ParamInfo* info = findParameter(p.table, p.key);
    if (!info) {
        std::string message = "unknown key '" + p.key + "' in " + (isLight ? "[[light]]" : "[" + p.table + "]");
        const std::string hint = nearestName(p.key, keysOf(p.table));
        if (!hint.empty()) message += "; did you mean '" + hint + "'?";
        fail(origin, none, message);
    }
    std::vector<LightParams>& lights = scene.base.lights;
    if (isLight && p.index > int(lights.size()))
        fail(origin, none,
             "light[" + std::to_string(p.index) + "] does not exist (the scene has " +
                 countOf((long long)lights.size(), "light") + "; light[" + std::to_string(lights.size()) + "] adds one)");
    const ParamValue v = readValue(origin, *info, value, info->path(std::max(p.index, 0)));
    if (isLight && p.index == int(lights.size())) lights.emplace_back();
    info->set(scene.base, std::max(p.index, 0), v);
    scene.locations[info->path(std::max(p.index, 0))] = origin.at(none);
}

Scene parse(const std::string& text, const std::string& name, const std::vector<std::string>& overrides,
            const std::string& directory)
{
    const Origin origin{name, true};
    toml::table root;
    try {
        root = toml::parse(text, name);
    } catch (const toml::parse_error& error) {
        throw SceneError(origin.at(error.source()), std::string(error.description()));
    }
    Loader loader;
    loader.scene.path = name;
    loader.scene.directory = directory;
    FrameParams& base = loader.scene.base;

    for (auto&& [key, node] : root) {
        const std::string table(key.str());
        if (table == "light") {
            const toml::array* array = node.as_array();
            if (!array || !(array->empty() || array->is_array_of_tables()))
                fail(origin, node.source(), "light: expected an array of tables [[light]], got " + describe(node));
            continue;
        }
        if (table != "animation" &&
            std::find(sceneTables().begin(), sceneTables().end(), table) == sceneTables().end())
            failTable(origin, key.source(), table);
        if (!node.is_table()) fail(origin, node.source(), table + ": expected a table [" + table + "], got " + describe(node));
    }
    for (const std::string& table : sceneTables()) {
        const toml::node* node = root.get(table);
        if (!node) continue;
        if (table == "light") {
            base.lights.clear();
            int index = 0;
            for (const toml::node& light : *node->as_array()) {
                base.lights.emplace_back();
                readTable(origin, *light.as_table(), "light", index++, loader.scene);
            }
        } else {
            readTable(origin, *node->as_table(), table, 0, loader.scene);
        }
    }
    if (const toml::node* animation = root.get("animation")) loader.readAnimation(origin, *animation->as_table());
    for (const std::string& o : overrides) loader.applyOverride(o);
    loader.resolveTracks();
    validateScene(loader.scene);
    return std::move(loader.scene);
}

std::string directoryOf(const std::string& path)
{
    const size_t slash = path.rfind('/');
    if (slash == std::string::npos) return ".";
    if (slash == 0) return "/";
    return path.substr(0, slash);
}

} // namespace

Scene parseScene(const std::string& text, const std::string& name, const std::vector<std::string>& overrides,
                 const std::string& directory)
{
    return parse(text, name, overrides, directory);
}

Scene loadScene(const std::string& path, const std::vector<std::string>& overrides)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError("cannot read scene " + quotedName(path));
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw IoError("cannot read scene " + quotedName(path));
    return parse(text.str(), path, overrides, directoryOf(path));
}

std::vector<int> defaultFrames(const Scene& scene)
{
    if (!scene.animation.isAnimated) return {1};
    std::vector<int> frames;
    for (int f = scene.animation.firstFrame; f <= scene.animation.lastFrame; ++f) frames.push_back(f);
    return frames;
}

namespace {
std::string resolve(const Scene& scene, const std::string& path)
{
    if (path.empty() || path.front() == '/' || scene.directory.empty() || scene.directory == ".") return path;
    return scene.directory + "/" + path;
}
Quatd normalized(const Quatd& q) { return q / norm(q); }
} // namespace

FrameParams evaluateFrame(const Scene& scene, int frame)
{
    FrameParams p = scene.base;
    p.frame = frame;
    for (const Track& track : scene.animation.tracks) {
        ParamPath path;
        parsePath(track.target, path);
        const ParamInfo* info = findParameter(path.table, path.key);
        const int index = std::max(path.index, 0);
        ParamValue v{evaluateTrack(track, double(frame)), {}};
        if (!track.isOrientation) {
            for (double& x : v.numbers) x = std::clamp(x, info->minimum, info->maximum);
        }
        info->set(p, index, v);
    }
    p.fractal.sliceLeft = normalized(p.fractal.sliceLeft);
    p.fractal.sliceRight = normalized(p.fractal.sliceRight);
    if (p.camera.hasOrientation) {
        p.camera.orientation = normalized(p.camera.orientation);
        if (p.camera.orbitDistance > 0)
            p.camera.position = p.camera.lookAt - rotate(p.camera.orientation, Vec3d(0, 0, 1)) * p.camera.orbitDistance;
    }
    p.output.image = resolve(scene, p.output.image);
    p.output.vdb = resolve(scene, p.output.vdb);
    p.output.preview = resolve(scene, p.output.preview);
    return p;
}

/// Whether two materials ask the volume for the same `orbit_trap` grid (none, or the same trap).
static bool sameOrbitTrap(const MaterialParams& a, const MaterialParams& b)
{
    const bool ta = a.colorMode == ColorMode::OrbitTrap, tb = b.colorMode == ColorMode::OrbitTrap;
    if (ta != tb) return false;
    return !ta || (a.trapShape == b.trapShape && a.trapPoint == b.trapPoint && a.trapNormal == b.trapNormal);
}

bool isSameVolume(const FrameParams& a, const FrameParams& b)
{
    // Every [fractal] and [volume] entry of the parameter table, so that a parameter
    // added there is part of the volume's identity without a second list to forget.
    for (const ParamInfo& p : sceneParameters()) {
        const std::string table = p.table;
        if (table != "fractal" && table != "volume") continue;
        if (!(p.get(a, 0) == p.get(b, 0))) return false;
    }
    return sameOrbitTrap(a.material, b.material);
}

bool isSetByOverride(const Scene& scene, const std::string& path)
{
    const auto it = scene.locations.find(path);
    return it != scene.locations.end() && it->second.file.rfind(kOverrideOrigin, 0) == 0;
}

} // namespace hamilton
