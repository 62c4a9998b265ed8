#include "core/animation.h"

#include "core/interpolation.h"
#include "core/rotation.h"

#include <algorithm>

namespace hamilton {

const std::vector<InterpolationInfo>& interpolationTable()
{
    static const std::vector<InterpolationInfo> table = {
        {Interpolation::Step, "step", true, true, "the previous key's value until the next key"},
        {Interpolation::Linear, "linear", true, false, "straight lines between keys"},
        {Interpolation::Smooth, "smooth", true, false, "ease in/out (smoothstep) between every pair of keys"},
        {Interpolation::CatmullRom, "catmull-rom", true, false,
         "cubic spline through the keys (non-uniform Catmull-Rom tangents)"},
        {Interpolation::Slerp, "slerp", false, true, "great-arc rotation at constant angular speed between keys"},
        {Interpolation::Spline, "spline", false, true, "C¹ quaternion spline through the keys"},
        {Interpolation::Euler, "euler", false, true,
         "linear in the Euler angles of the track's order (shows gimbal lock)"},
    };
    return table;
}

const char* interpolationName(Interpolation mode)
{
    for (const InterpolationInfo& info : interpolationTable())
        if (info.mode == mode) return info.name;
    return "?";
}

namespace {

Quatd toQuat(const std::vector<double>& v) { return Quatd(v[0], v[1], v[2], v[3]) / norm(Quatd(v[0], v[1], v[2], v[3])); }
std::vector<double> fromQuat(const Quatd& q) { return {q.w, q.x, q.y, q.z}; }

/// The key's rotation as Euler angles (radians) of `order`, intrinsic.
Vec3d eulerAngles(const Key& key, const std::string& order)
{
    if (key.form == KeyForm::Euler && key.order == order)
        return {radians(key.eulerDegrees.x), radians(key.eulerDegrees.y), radians(key.eulerDegrees.z)};
    return toEuler(toQuat(key.value), parseEulerOrder(order), EulerFrame::Intrinsic);
}

/// Tangent (value per frame) of component c at key i: Bessel in the interior,
/// the one-sided chord at the ends.
double tangent(const std::vector<Key>& keys, size_t i, size_t c)
{
    const auto f = [&](size_t k) { return double(keys[k].frame); };
    const auto v = [&](size_t k) { return keys[k].value[c]; };
    if (i == 0) return (v(1) - v(0)) / (f(1) - f(0));
    if (i + 1 == keys.size()) return (v(i) - v(i - 1)) / (f(i) - f(i - 1));
    return besselTangent(f(i - 1), v(i - 1), f(i), v(i), f(i + 1), v(i + 1));
}

} // namespace

std::vector<double> evaluateTrack(const Track& track, double frame)
{
    const std::vector<Key>& keys = track.keys;
    if (keys.empty()) return {};
    const auto finish = [&](std::vector<double> v) {
        if (track.isOrientation) return fromQuat(toQuat(v));
        return v;
    };
    if (keys.size() == 1 || frame <= keys.front().frame) return finish(keys.front().value);
    if (frame >= keys.back().frame) return finish(keys.back().value);
    size_t i = 0;
    while (i + 2 < keys.size() && frame >= keys[i + 1].frame) ++i;
    const Key& a = keys[i];
    const Key& b = keys[i + 1];
    const double h = double(b.frame - a.frame);
    const double t = (frame - a.frame) / h;

    switch (track.interpolation) {
    case Interpolation::Step: return finish(a.value);
    case Interpolation::Linear:
    case Interpolation::Smooth: {
        const double u = track.interpolation == Interpolation::Smooth ? smoothStep(t) : t;
        std::vector<double> v(a.value.size());
        for (size_t c = 0; c < v.size(); ++c) v[c] = lerp(a.value[c], b.value[c], u);
        return finish(v);
    }
    case Interpolation::CatmullRom: {
        std::vector<double> v(a.value.size());
        for (size_t c = 0; c < v.size(); ++c)
            v[c] = hermite(a.value[c], tangent(keys, i, c), b.value[c], tangent(keys, i + 1, c), h, t);
        return finish(v);
    }
    case Interpolation::Slerp: return fromQuat(slerp(toQuat(a.value), toQuat(b.value), t));
    case Interpolation::Spline: {
        std::vector<OrientationKey<double>> spline;
        for (const Key& k : keys) spline.push_back({double(k.frame), toQuat(k.value)});
        return fromQuat(OrientationSpline<double>(std::move(spline)).evaluate(frame));
    }
    case Interpolation::Euler: {
        const Vec3d ea = eulerAngles(a, track.order);
        const Vec3d eb = eulerAngles(b, track.order);
        const Vec3d e(lerp(ea.x, eb.x, t), lerp(ea.y, eb.y, t), lerp(ea.z, eb.z, t));
        return fromQuat(quatFromEuler(e, parseEulerOrder(track.order), EulerFrame::Intrinsic));
    }
    }
    return finish(a.value);
}

} // namespace hamilton
