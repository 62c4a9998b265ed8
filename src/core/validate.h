#pragma once
/// \file validate.h
/// Checks of values that are valid one by one but not together: a camera whose
/// position is its look_at, an up vector along the view, a directional light
/// with no direction. One place for them, used by the scene loader (so
/// `hamilton check` and `hamilton render` refuse the same scenes, with the
/// file:line:col of the value to blame) and by the renderer's own objects
/// (Camera, Shader) for parameters built in code.

#include "core/params.h"

#include <optional>
#include <string>
#include <vector>

namespace hamilton {

struct Scene;

/// A problem found by a check: the parameters to blame, most likely first
/// ("camera.up", "light[1].direction"; "camera.look_at" and "camera.position"
/// when they coincide), and the message.
struct Problem {
    std::vector<std::string> keys;
    std::string message;
};

/// The first problem of a camera, if any: non-finite values, a field of view
/// outside (0, 180) degrees, a zero orientation, position equal to look_at,
/// a zero up vector or one parallel to the view direction.
std::optional<Problem> cameraProblem(const CameraParams& camera);

/// The first problem of light number `index`, if any: a directional light with
/// a zero or non-finite direction.
std::optional<Problem> lightProblem(const LightParams& light, int index);

/// The first problem of a material, if any: a palette or orbit_trap color mode
/// with an empty palette, an orbit-trap plane with a zero normal.
std::optional<Problem> materialProblem(const MaterialParams& material);

/// The first problem of the output settings, if any: an output.compression that is
/// not OpenEXR's name[:level] (a level only for zip and zips, 1 to 9), or a lossy one
/// (pxr24, b44, b44a, dwaa, dwab) while output.layers holds a float layer.
std::optional<Problem> outputProblem(const OutputSettings& output);

/// The first problem of the render settings, if any: max_samples below samples
/// while adaptive sampling is on (the message says how to raise it).
std::optional<Problem> renderProblem(const RenderSettings& render);

/// The first problem of the fractal, if any: under convention = "pov", a
/// max_iterations below 2 or a c it cannot match (core/convention.h).
std::optional<Problem> fractalProblem(const FractalParams& fractal, const VolumeParams* volume = nullptr);

/// The first problem of the parameters of one frame (fractal, camera, render,
/// lights, material, output).
std::optional<Problem> frameProblem(const FrameParams& params);

/// Throws SceneError for the first problem of `params` (a frame of `scene`), at
/// the track that animates a blamed parameter, else where the first blamed
/// parameter that is not a default was set, else the scene file; "at frame N"
/// is added for animated scenes.
void validateFrame(const Scene& scene, const FrameParams& params);

/// The frames whose parameters stand for every frame of the scene's range: its
/// first frame, and each frame after the first key of all tracks up to their last
/// key (within the range). Tracks hold their end values outside their keys, so a
/// frame up to the first key has the range's first frame's parameters, and one
/// after the last key the last key's frame's; each set is stood for by its first
/// frame, so validation reports the first frame with a problem, as a walk over the
/// whole range would. A still: {1}. Increasing, no repeats: the work is the keys'
/// span, not the range's (a range of 1,000,000 frames keyed at 1 and 3 is 3 frames).
std::vector<int> representativeFrames(const Scene& scene);

/// validateFrame for each of representativeFrames(scene): the first problem of any
/// frame of the animation range (or the still), at the first frame that has it.
void validateScene(const Scene& scene);

} // namespace hamilton
