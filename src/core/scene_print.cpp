// Printing a scene back as TOML (`hamilton check`), its hash, and the docs table,
// all from the declarations of scene_params.cpp.

#include "core/scene.h"

#include "core/scene_params.h"
#include "util/format.h"
#include "util/hash.h"

#include <cstdint>
#include <cstdio>
#include <locale>
#include <sstream>

namespace hamilton {

namespace {

std::string quoted(const std::string& s)
{
    std::string out = "\"";
    for (const char ch : s) {
        const unsigned char c = static_cast<unsigned char>(ch);
        if (ch == '"' || ch == '\\') {
            out += '\\';
            out += ch;
        } else if (c < 0x20 || c == 0x7f) {
            char buffer[8];
            std::snprintf(buffer, sizeof buffer, "\\u%04x", unsigned(c));
            out += buffer;
        } else {
            out += ch;
        }
    }
    return out + "\"";
}

std::string list(const std::vector<double>& v, size_t begin, size_t count)
{
    std::string s = "[";
    for (size_t k = 0; k < count; ++k) s += (k ? ", " : "") + formatReal(v[begin + k]);
    return s + "]";
}

std::string vec3Text(const Vec3d& v) { return list({v.x, v.y, v.z}, 0, 3); }

/// A parameter value as TOML text.
std::string valueText(const ParamInfo& info, const ParamValue& v)
{
    switch (info.type) {
    case ParamType::Bool: return v.numbers[0] != 0 ? "true" : "false";
    case ParamType::Int: return std::to_string(static_cast<long long>(v.numbers[0]));
    case ParamType::Real: return formatReal(v.numbers[0]);
    case ParamType::Vec3: return list(v.numbers, 0, 3);
    case ParamType::Complex: return list(v.numbers, 0, 2);
    case ParamType::Quat:
    case ParamType::Orientation: return list(v.numbers, 0, 4);
    case ParamType::Bounds: return "[" + list(v.numbers, 0, 3) + ", " + list(v.numbers, 3, 3) + "]";
    case ParamType::Range: return list(v.numbers, 0, 2);
    case ParamType::String:
    case ParamType::Enum: return quoted(v.text);
    case ParamType::ColorList: {
        std::string s = "[";
        for (size_t k = 0; k + 2 < v.numbers.size(); k += 3) s += (k ? ", " : "") + list(v.numbers, k, 3);
        return s + "]";
    }
    case ParamType::NameList: {
        std::string s = "[";
        for (size_t k = 0; k < v.numbers.size(); ++k)
            s += (k ? ", " : "") + quoted(info.enums->nameOf(int(v.numbers[k])));
        return s + "]";
    }
    }
    return "";
}

void printTable(std::ostream& os, const FrameParams& p, const std::string& table, int index)
{
    for (const ParamInfo& info : sceneParameters()) {
        if (table != info.table || !info.isPresent(p, index)) continue;
        os << info.key << " = " << valueText(info, info.get(p, index)) << "\n";
    }
}

std::string keyValueText(const Track& track, const Key& key)
{
    switch (key.form) {
    case KeyForm::AxisAngle:
        return "{ axis = " + vec3Text(key.axis) + ", angle = " + formatReal(key.angleDegrees) + " }";
    case KeyForm::Euler:
        return "{ euler = " + vec3Text(key.eulerDegrees) + ", order = " + quoted(key.order) + " }";
    case KeyForm::Plain: break;
    }
    if (key.value.size() == 1 && !track.isOrientation) {
        // Integers stay integers (an Int parameter rejects 10.0).
        const size_t dot = track.target.find('.');
        const ParamInfo* info = nullptr;
        for (const ParamInfo& p : sceneParameters())
            if (track.target.substr(dot + 1) == p.key && track.target.compare(0, std::string(p.table).size(), p.table) == 0)
                info = &p;
        if (info && info->type == ParamType::Int) return std::to_string(static_cast<long long>(key.value[0]));
        return formatReal(key.value[0]);
    }
    return list(key.value, 0, key.value.size());
}

} // namespace

std::string toToml(const Scene& scene)
{
    std::ostringstream os;
    os.imbue(std::locale::classic()); // no digit grouping in frame numbers
    const FrameParams& p = scene.base;
    os << "# The effective scene (hamilton check): every parameter, defaults included.\n";
    if (p.lights.empty()) os << "light = []\n";
    for (const std::string& table : sceneTables()) {
        if (table == "light") {
            for (size_t i = 0; i < p.lights.size(); ++i) {
                os << "\n[[light]]\n";
                printTable(os, p, table, int(i));
            }
            continue;
        }
        os << "\n[" << table << "]\n";
        printTable(os, p, table, 0);
    }
    const Animation& a = scene.animation;
    if (a.isAnimated) {
        os << "\n[animation]\n"
           << "frames = [" << a.firstFrame << ", " << a.lastFrame << "]\n"
           << "fps = " << formatReal(a.fps) << "\n";
        for (const Track& track : a.tracks) {
            os << "\n[[animation.track]]\n"
               << "target = " << quoted(track.target) << "\n"
               << "interpolation = " << quoted(interpolationName(track.interpolation)) << "\n";
            if (track.isOrientation) os << "order = " << quoted(track.order) << "\n";
            os << "keys = [\n";
            for (const Key& key : track.keys)
                os << "  { frame = " << key.frame << ", value = " << keyValueText(track, key) << " },\n";
            os << "]\n";
        }
    }
    return os.str();
}

std::string sceneHash(const Scene& scene)
{
    return hex16(fnv1a(toToml(scene))); // over the canonical text
}

namespace {

std::string typeName(const ParamInfo& info)
{
    switch (info.type) {
    case ParamType::Bool: return "bool";
    case ParamType::Int: return "integer";
    case ParamType::Real: return "number";
    case ParamType::Vec3: return "[x, y, z]";
    case ParamType::Complex: return "[re, im]";
    case ParamType::Quat: return "[w, x, y, z]";
    case ParamType::Orientation: return "rotation";
    case ParamType::Bounds: return "[[x, y, z], [x, y, z]]";
    case ParamType::String: return "string";
    case ParamType::Enum: return info.enums->list();
    case ParamType::ColorList: return "[[r, g, b], ...]";
    case ParamType::Range: return "[lo, hi]";
    case ParamType::NameList: return "array of " + info.enums->list();
    }
    return "";
}

std::string rangeCell(const ParamInfo& info)
{
    switch (info.type) {
    case ParamType::Int:
    case ParamType::Real:
    case ParamType::Vec3:
    case ParamType::Complex:
    case ParamType::Quat:
    case ParamType::Bounds:
    case ParamType::ColorList:
    case ParamType::Range:
        if (info.minimum <= -1e6 && info.maximum >= 1e6) return "";
        if (info.type == ParamType::Int)
            return std::to_string(static_cast<long long>(info.minimum)) + " … " +
                   std::to_string(static_cast<long long>(info.maximum));
        return formatReal(info.minimum) + " … " + formatReal(info.maximum);
    default: return "";
    }
}

std::string escapeCell(std::string s)
{
    std::string out;
    for (char c : s) {
        if (c == '|') out += "\\|";
        else out += c;
    }
    return out;
}

} // namespace

std::string parameterTableMarkdown()
{
    std::ostringstream os;
    os.imbue(std::locale::classic());
    FrameParams defaults;
    os << "| Parameter | Type | Default | Unit | Range | Description |\n"
       << "|---|---|---|---|---|---|\n";
    for (const ParamInfo& info : sceneParameters()) {
        std::string name = info.isArrayTable() ? std::string("light[N].") + info.key : info.path();
        if (info.alias) name += " (or " + std::string(info.alias) + ")";
        const std::string value = info.isPresent(defaults, 0) ? valueText(info, info.get(defaults, 0)) : "(absent)";
        os << "| `" << name << "` | " << escapeCell(typeName(info)) << " | `" << escapeCell(value) << "` | "
           << info.unit << " | " << rangeCell(info) << " | " << escapeCell(info.doc) << " |\n";
    }
    os << "| `animation.frames` | [first, last] | keyed range | frames | | frames rendered without --frames |\n"
       << "| `animation.fps` | number | `24.0` | frames/s | 0.001 … 1000.0 | playback rate (metadata) |\n"
       << "| `animation.track[N].target` | string | | | | parameter path, e.g. `fractal.slice`, "
          "`light[0].position` |\n"
       << "| `animation.track[N].interpolation` | string | `\"linear\"`, orientations `\"slerp\"` | | | ";
    bool first = true;
    for (const InterpolationInfo& i : interpolationTable()) {
        os << (first ? "" : "; ") << "`" << i.name << "`" << (i.orientation && !i.numeric ? " (orientations)" : "")
           << (i.orientation && i.numeric ? " (all)" : "") << ": " << i.doc;
        first = false;
    }
    os << " |\n"
       << "| `animation.track[N].order` | string | `\"xyz\"` | | | Euler order of `euler` interpolation "
          "(intrinsic; xyz, xzy, yxz, yzx, zxy, zyx, xyx, xzx, yxy, yzy, zxz, zyz) |\n"
       << "| `animation.track[N].keys` | array | | | | `{ frame = N, value = V }`, V of the target's type |\n";
    return os.str();
}

} // namespace hamilton
