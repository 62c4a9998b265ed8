#pragma once
/// \file bench_povray.h
/// The POV-Ray 3.7 version of a Hamilton frame, for the benchmarks that compare with
/// POV-Ray's julia_fractal (bench_render, bench_batch, bench_commands), and the
/// command line that renders it.
///
/// The scene is the frame's camera, first light and flat material: POV-Ray's
/// `julia_fractal` with `slice <0,0,0,1>, w` samples x + y i + z j + w k, Hamilton's
/// slice (docs/DESIGN.md §3.4). POV-Ray's camera is left-handed and its `angle`
/// horizontal: `right -x*aspect` with the horizontal field of view of our vertical
/// one shows our view (world +x on the image's left, §3.5). Hard shadows (POV-Ray's
/// default), no anti-aliasing (-A), black background, `max_iteration` =
/// fractal.max_iterations, `precision` as given (200: converged, bench_render's
/// comment; 15: POV-Ray's sample scenes). With `animated`, the slice is POV-Ray's
/// `clock` (set by +KI/+KF on the command line).

#include "core/params.h"
#include "core/scene.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace hamilton::bench {

inline std::string povrayScene(const FrameParams& p, double precision, bool animated = false)
{
    constexpr double kPi = 3.14159265358979323846;
    const double aspect = double(p.render.width) / double(p.render.height);
    const double horizontalDegrees =
        2.0 * std::atan(std::tan(p.camera.fov * 0.5 * kPi / 180.0) * aspect) * 180.0 / kPi;
    const LightParams& l = p.lights.at(0);
    const Vec3d light = l.color * l.intensity;
    const Quatd& c = p.fractal.c;
    char slice[64];
    if (animated) std::snprintf(slice, sizeof slice, "clock");
    else std::snprintf(slice, sizeof slice, "%.17g", p.fractal.slice);
    char text[2048];
    std::snprintf(text, sizeof text,
                  "#version 3.7;\n"
                  "global_settings { assumed_gamma 1.0 }\n"
                  "background { rgb 0 }\n"
                  "camera { perspective location <%.17g, %.17g, %.17g> look_at <%.17g, %.17g, %.17g>\n"
                  "         up <%.17g, %.17g, %.17g> right -x * %.17g angle %.17g }\n"
                  "light_source { <%.17g, %.17g, %.17g> color rgb <%.17g, %.17g, %.17g> }\n"
                  "julia_fractal {\n"
                  "  <%.17g, %.17g, %.17g, %.17g> quaternion %s\n"
                  "  max_iteration %d precision %g\n"
                  "  slice <0, 0, 0, 1>, %s\n"
                  "  pigment { rgb <%.17g, %.17g, %.17g> }\n"
                  "  finish { ambient %.17g diffuse %.17g specular %.17g }\n"
                  "}\n",
                  p.camera.position.x, p.camera.position.y, p.camera.position.z, p.camera.lookAt.x,
                  p.camera.lookAt.y, p.camera.lookAt.z, p.camera.up.x, p.camera.up.y, p.camera.up.z, aspect,
                  horizontalDegrees, l.position.x, l.position.y, l.position.z, light.x, light.y, light.z, c.w, c.x,
                  c.y, c.z, p.fractal.formula == Formula::Z3 ? "cube" : "sqr", p.fractal.maxIterations, precision,
                  slice, p.material.albedo.x, p.material.albedo.y, p.material.albedo.z, p.material.ambient,
                  p.material.diffuse, p.material.specular);
    return text;
}

/// The povray command line that renders `pov` to `png` at width × height with
/// `threads` render threads, no anti-aliasing, no display, no gamma correction, quiet;
/// with `clock`, frames [firstFrame, lastFrame] in one animated invocation with the
/// clock running linearly from clockFirst to clockLast.
struct PovrayAnimation {
    int firstFrame = 0, lastFrame = 0;
    double clockFirst = 0, clockLast = 0;
};

inline std::vector<std::string> povrayCommand(const std::string& pov, const std::string& png, int width, int height,
                                              int threads, const PovrayAnimation* clock = nullptr)
{
    std::vector<std::string> args = {"povray", "+I" + pov, "+O" + png, "+W" + std::to_string(width),
                                     "+H" + std::to_string(height), "-A", "+WT" + std::to_string(threads),
                                     "-D", "-V", "-GA", "+FN"};
    if (clock) {
        char first[64], last[64];
        std::snprintf(first, sizeof first, "+KI%.17g", clock->clockFirst);
        std::snprintf(last, sizeof last, "+KF%.17g", clock->clockLast);
        args.insert(args.end(), {"+KFI" + std::to_string(clock->firstFrame),
                                 "+KFF" + std::to_string(clock->lastFrame), first, last});
    }
    return args;
}

/// POV-Ray's clock over `frames` (frames.front() to frames.back()): true when the
/// frames are consecutive and the scene's slice is linear in the frame on them (to
/// 1e-9), so that +KI/+KF render the same slices; else there is no like-for-like
/// animated comparison.
inline bool povrayClock(const Scene& scene, const std::vector<int>& frames, PovrayAnimation& clock)
{
    if (frames.empty()) return false;
    const int f0 = frames.front(), f1 = frames.back();
    clock = {f0, f1, evaluateFrame(scene, f0).fractal.slice, evaluateFrame(scene, f1).fractal.slice};
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const int f = frames[i];
        const double w = f1 == f0 ? clock.clockFirst
                                  : clock.clockFirst + (clock.clockLast - clock.clockFirst) * double(f - f0) / (f1 - f0);
        if (f != f0 + int(i) || std::fabs(evaluateFrame(scene, f).fractal.slice - w) > 1e-9) return false;
    }
    return true;
}

} // namespace hamilton::bench
