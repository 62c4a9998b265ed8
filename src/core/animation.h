#pragma once
/// \file animation.h
/// Keyframed animation tracks over scene parameters.
///
/// A track animates one parameter (its `target`, a dotted path such as
/// `fractal.slice`, `camera.position`, `light[0].position`, `camera.orientation`)
/// through keys at integer frames. Between two keys the track's interpolation
/// decides the value; before the first key and after the last the value holds.
///
/// Numeric tracks (scalars, 3-vectors, the 4 components of fractal.c) interpolate
/// component by component with `step`, `linear`, `smooth` (smoothstep ease in/out
/// between every pair of keys) or `catmull-rom` (a cubic Hermite spline through the
/// keys with the non-uniform Catmull-Rom (Bessel) tangents of interpolation.h, the
/// one-sided chord slope at the ends, so a two-key track is linear).
///
/// Orientation tracks (camera.orientation, fractal.slice_left, fractal.slice_right)
/// interpolate unit quaternions with `step`, `slerp` (constant angular speed between
/// keys), `spline` (a C¹ quaternion spline through the keys, interpolation.h) or `euler`
/// (the keys' Euler angles in the track's `order`, interpolated linearly and
/// converted back: the gimbal-lock artefact, kept for comparison).

#include "util/error.h"
#include "core/quat.h"

#include <string>
#include <vector>

namespace hamilton {

/// How a track interpolates between its keys. One table (interpolationNames)
/// maps these to the scene file's strings.
enum class Interpolation { Step, Linear, Smooth, CatmullRom, Slerp, Spline, Euler };

/// The scene-file name of an interpolation ("catmull-rom").
const char* interpolationName(Interpolation mode);
/// Every interpolation with its name and one-line doc, in declaration order.
struct InterpolationInfo {
    Interpolation mode;
    const char* name;
    bool numeric;      ///< allowed on numeric (scalar, vector, fractal.c) tracks
    bool orientation;  ///< allowed on orientation tracks
    const char* doc;
};
const std::vector<InterpolationInfo>& interpolationTable();

/// How a key's value was written in the scene file (printed back the same way).
enum class KeyForm {
    Plain,      ///< a number or an array of numbers
    AxisAngle,  ///< { axis = [x, y, z], angle = degrees }
    Euler       ///< { euler = [a, b, c] (degrees), order = "xyz" }
};

/// One key: the value of the target at `frame`.
struct Key {
    int frame = 1;
    /// The value as numbers: 1 for scalars, 3 for vectors, 4 for quaternions
    /// (w, x, y, z; for orientation keys always the unit quaternion of the key).
    std::vector<double> value;
    KeyForm form = KeyForm::Plain;
    Vec3d axis{0, 0, 1};       ///< KeyForm::AxisAngle
    double angleDegrees = 0;   ///< KeyForm::AxisAngle
    Vec3d eulerDegrees{0, 0, 0}; ///< KeyForm::Euler
    std::string order = "xyz"; ///< KeyForm::Euler: the named order of rotation.h
};

/// One animated parameter.
struct Track {
    std::string target;              ///< dotted parameter path, e.g. "light[0].position"
    Interpolation interpolation = Interpolation::Linear;
    std::string order = "xyz";       ///< Euler order used by Interpolation::Euler
    std::vector<Key> keys;           ///< sorted by frame, frames distinct
    bool isOrientation = false;      ///< keys are unit quaternions
    SourceLocation where;            ///< where the track was declared (for messages)
};

/// The animation of a scene: its frame range, rate and tracks.
struct Animation {
    bool isAnimated = false;         ///< an [animation] table was given
    int firstFrame = 1;
    int lastFrame = 1;
    double fps = 24.0;               ///< frames per second (metadata for players)
    std::vector<Track> tracks;
};

/// The value of `track` at `frame` (numbers as in Key::value).
std::vector<double> evaluateTrack(const Track& track, double frame);

/// Smoothstep ease in/out: 3t² − 2t³ for t in [0, 1].
inline double smoothStep(double t) { return t * t * (3.0 - 2.0 * t); }

} // namespace hamilton
