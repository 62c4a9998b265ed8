#pragma once
/// \file scene.h
/// The scene: a TOML file (see scenes/README.md for every parameter) loaded into
/// static frame parameters plus animation tracks, with `--set key=value` overrides.
///
/// Every parameter is declared once, in scene_params.cpp (name, type, default,
/// unit, doc, range); that declaration drives parsing, overrides, printing
/// (toToml, `hamilton check`) and the generated table of scenes/README.md.
/// Errors are SceneError with `file:line:col` and, for near-miss keys, a
/// "did you mean" hint.

#include "core/animation.h"
#include "core/params.h"
#include "util/error.h"

#include <map>
#include <string>
#include <vector>

namespace hamilton {

/// A loaded scene: the static values, the animation, and where it came from.
struct Scene {
    std::string path;        ///< the scene file as given ("" for scenes parsed from text)
    std::string directory;   ///< directory that relative output paths are resolved against
    FrameParams base;        ///< static values (defaults, file, overrides), paths as written
    Animation animation;     ///< frame range, fps, tracks
    /// Where each parameter that is not a default was set ("camera.up",
    /// "light[1].direction" → file:line:col, or "--set KEY=VALUE"), for messages
    /// about values that are valid one by one but not together (validate.h).
    std::map<std::string, SourceLocation> locations;
};

/// Whether the parameter at `path` ("output.preview") took its value from a `--set`
/// override (the last word on it), not from the scene file or its default.
bool isSetByOverride(const Scene& scene, const std::string& path);

/// Loads a scene file and applies overrides ("key=value", the value parsed as a TOML
/// value: `fractal.slice=0.25`, `light[0].position=[1,2,3]`,
/// `output.image="out/a.####.exr"`; a bare word is taken as a string). Throws
/// SceneError (file:line:col) for malformed TOML, unknown keys, wrong types and
/// out-of-range values, IoError when the file cannot be read.
Scene loadScene(const std::string& path, const std::vector<std::string>& overrides = {});

/// Parses a scene from text. `name` is used in messages; relative paths resolve
/// against `directory`.
Scene parseScene(const std::string& text, const std::string& name,
                 const std::vector<std::string>& overrides = {}, const std::string& directory = ".");

/// The parameters of `frame`: the static values with every track evaluated at
/// `frame`, output paths resolved against the scene's directory (patterns kept).
FrameParams evaluateFrame(const Scene& scene, int frame);

/// The frames rendered when no --frames is given: the animation range, or {1}.
std::vector<int> defaultFrames(const Scene& scene);

/// A stable hash (16 hex digits, FNV-1a 64 of toToml) of the effective scene.
std::string sceneHash(const Scene& scene);

/// The effective scene as TOML (every parameter, defaults included, shortest
/// round-trip numbers, locale-independent); parseScene(toToml(s)) gives s again.
std::string toToml(const Scene& scene);

/// The Markdown table of every scene parameter (the body of scenes/README.md's
/// "Parameters" section).
std::string parameterTableMarkdown();

/// True when the fractal and volume parameters are identical, and so is the orbit
/// trap when either colors by it (the volume's `orbit_trap` grid), i.e. one volume
/// serves both frames.
bool isSameVolume(const FrameParams& a, const FrameParams& b);

} // namespace hamilton
