#pragma once
/// \file params.h
/// The parameters of one frame: everything needed to build the volume and render
/// the picture, after animation tracks have been evaluated. Plain values with the
/// defaults of the design; the scene loader (scene.h) fills them from TOML and is
/// the one place that declares names, units and documentation of each.

#include "core/quat.h"
#include "core/vec3.h"

#include <string>
#include <vector>

namespace hamilton {

enum class Formula { Z2, Z3 };           ///< z ← z² + c or z ← z³ + c
enum class SurfaceMode { Distance, Escape }; ///< ε-offset surface or ∂K_N
enum class LightType { Point, Directional };
enum class ColorMode { Flat, Palette };

/// The fractal: a 3D slice of the 4D quaternion Julia set of c.
struct FractalParams {
    Quatd c{-0.291, -0.399, 0.339, 0.437}; ///< Julia constant (real, i, j, k)
    double slice = 0.0;                     ///< w: the k component of every sample point
    Quatd sliceLeft{1, 0, 0, 0};            ///< 4D rotation of the slice: p4 ↦ l · p4 · r
    Quatd sliceRight{1, 0, 0, 0};
    Formula formula = Formula::Z2;
    int maxIterations = 10;
    double bailout = 4.0;                   ///< escape radius R (|z| > R escapes)
    double epsilon = -1.0;                  ///< surface offset, world units; < 0: half a voxel
    SurfaceMode surface = SurfaceMode::Distance;

    /// The effective ε for a given voxel size (world units).
    double epsilonFor(double voxelSize) const { return epsilon < 0 ? 0.5 * voxelSize : epsilon; }
};

/// The sampled volume: an axis-aligned box of world space and its voxel size.
struct VolumeParams {
    Vec3d boundsMin{-1.5, -1.5, -1.5};      ///< world units
    Vec3d boundsMax{1.5, 1.5, 1.5};         ///< world units
    double voxelSize = 3.0 / 512.0;         ///< world units
    int band = 3;                           ///< narrow-band half-width, voxels
    bool halfFloat = false;                 ///< store grids as half floats in .vdb files
    double memoryLimitGiB = 0.0;            ///< refuse builds estimated above this; 0: a fraction of RAM
};

/// A pinhole camera. When `hasOrientation`, `orientation` (camera-to-world rotation
/// of the canonical camera looking along +z with +y up) replaces look_at/up.
struct CameraParams {
    Vec3d position{0, 0, -3.2};             ///< world units
    Vec3d lookAt{0, 0, 0};                  ///< world units
    Vec3d up{0, 1, 0};
    double fov = 40.0;                      ///< vertical field of view, degrees
    bool hasOrientation = false;
    Quatd orientation{1, 0, 0, 0};
    /// World units; > 0 with an orientation: the scene places the camera at
    /// look_at − orbitDistance · forward (an orbit about look_at), overriding position.
    /// Applied by evaluateFrame (scene.h); renderers just read position.
    double orbitDistance = 0.0;
};

struct LightParams {
    LightType type = LightType::Point;
    Vec3d position{3, 4, -5};               ///< point lights, world units
    Vec3d direction{-3, -4, 5};             ///< directional lights: direction the light travels
    Vec3d color{1, 1, 1};
    double intensity = 1.0;
};

struct MaterialParams {
    Vec3d albedo{0.9, 0.6, 0.3};            ///< flat colour (linear RGB)
    double diffuse = 0.8;
    double specular = 0.3;
    double shininess = 20.0;                ///< Blinn-Phong exponent
    double ambient = 0.1;
    ColorMode colorMode = ColorMode::Flat;
    std::vector<Vec3d> palette;             ///< colours over the smooth iteration count
};

struct RenderSettings {
    int width = 1920;                       ///< pixels
    int height = 1080;                      ///< pixels
    int samples = 1;                        ///< stratified samples per pixel
    bool shadows = true;
    int ambientOcclusion = 0;               ///< AO rays per hit; 0 = off
    double aoDistance = 0.5;                ///< world units
    Vec3d background{0, 0, 0};              ///< linear RGB; alpha is 0 there
    bool refine = false;                    ///< refine hits with the analytic distance estimate
};

struct OutputSettings {
    std::string image = "out/frame.####.exr"; ///< frame pattern (# or %04d)
    std::string vdb;                          ///< frame pattern for volumes; empty: none
};

/// Everything one frame needs, after evaluating the animation at `frame`.
struct FrameParams {
    int frame = 1;
    FractalParams fractal;
    VolumeParams volume;
    CameraParams camera;
    std::vector<LightParams> lights{LightParams{}};
    MaterialParams material;
    RenderSettings render;
    OutputSettings output;
};

} // namespace hamilton
