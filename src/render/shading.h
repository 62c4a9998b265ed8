#pragma once
/// \file shading.h
/// Blinn-Phong shading of a hit: point and directional lights with hard shadows,
/// ambient occlusion, and a flat colour or a palette over the smooth iteration count.
///
///   colour = albedo · ambient · AO
///          + Σ_lights V · intensity · colour_L · (k_d · albedo · max(0, n·l)
///                                                + k_s · max(0, n·h)^shininess)
/// with h = normalize(l + v), v towards the camera, V ∈ {0, 1} the shadow test. Lights
/// do not fall off with distance (intensity is the irradiance at the surface).
/// AO = 1 − (occluded rays)/N over N cosine-weighted rays of length ao_distance (the
/// cosine-weighted visibility, Zhukov et al. 1998), 1 when AO is off. Shadow and AO
/// rays start 2 voxels above the hit along n, so they leave the surface's band of
/// trilinear error before the marcher looks for a crossing.

#include "core/params.h"
#include "render/ray.h"

#include <cstdint>
#include <vector>

namespace hamilton::render {

struct ShadeResult {
    Vec3f color;    ///< linear RGB, not premultiplied
    Vec3f albedo;
};

/// Counts of secondary rays (per thread, summed by the renderer).
struct ShadeCounters {
    std::size_t shadowRays = 0;
    std::size_t aoRays = 0;
};

class Shader {
public:
    explicit Shader(const FrameParams& params);

    /// The surface colour at the hit; `pixel` and `sample` seed the AO rays.
    /// `shadowed`, when given, holds per light the answer of its shadow ray already
    /// traced (1 occluded, 0 not; −1: trace it here), e.g. in a packet of rays.
    ShadeResult shade(const Hit& hit, const Ray& ray, const Tracer& tracer, Tracer::Context& ctx,
                      std::uint64_t pixel, int sample, ShadeCounters* counters,
                      const signed char* shadowed = nullptr) const;

    std::size_t lightCount() const { return mLights.size(); }

    /// The shadow ray that shade traces towards light `light` from the hit, over
    /// [0, *tMax]; false when it traces none (shadows off, or the surface faces away).
    bool shadowRay(const Hit& hit, std::size_t light, float voxelSize, Ray* ray, float* tMax) const;

    /// The albedo at a smooth iteration count: flat, or the palette interpolated
    /// linearly over [0, max_iterations].
    Vec3f albedoAt(float iterations) const;

private:
    struct Light;
    /// Unit vector and distance from p to the light (infinite for a directional
    /// light); false when a point light sits at p.
    static bool towards(const Light& light, const Vec3f& p, Vec3f* l, float* distance);

    struct Light {
        bool isPoint;
        Vec3f position;   ///< point lights
        Vec3f toLight;    ///< directional lights: unit vector towards the light
        Vec3f radiance;   ///< colour · intensity
    };
    std::vector<Light> mLights;
    std::vector<Vec3f> mPalette;
    Vec3f mAlbedo;
    float mDiffuse, mSpecular, mShininess, mAmbient;
    float mMaxIterations;
    bool mShadows;
    int mAoRays;
    float mAoDistance;
    int mFrame;
};

} // namespace hamilton::render
