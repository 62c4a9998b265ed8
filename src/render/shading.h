#pragma once
/// \file shading.h
/// Blinn-Phong shading of a hit: point (sphere) and directional (disc) lights with
/// hard or soft shadows, a sky or a flat ambient term with ambient occlusion, and a
/// flat color or a palette over the smooth iteration count.
///
///   color = albedo · A
///          + Σ_lights intensity · color_L · S_L
/// with, for a hard light (radius 0, angle 0) towards the unit vector l,
///   S_L = V · (k_d · albedo · max(0, n·l) + k_s · max(0, n·h)^shininess),
/// h = normalize(l + v), v towards the camera, V ∈ {0, 1} the shadow test. Lights do not
/// fall off with distance: intensity is the irradiance at normal incidence.
///
/// Soft lights. A point light of radius R at distance D subtends the cone of half-angle
/// θ with sin θ = R / D; a directional light of `angle` degrees the cone of half-angle
/// angle / 2. The light's radiance is uniform over the cone and scaled so that an
/// unoccluded surface facing it receives `intensity`: L = E / (π sin²θ), since
/// ∫_cone cos dω = π sin²θ about the axis. Then
///   S_L = (1 / (π sin²θ)) ∫_cone V(ω) (k_d · albedo + k_s · (n·h_ω)^s / (n·ω)) (n·ω)⁺ dω,
/// estimated with N = render.shadow_samples directions ω_j uniform in solid angle over
/// the cone (pdf 1 / Ω, Ω = 2π (1 − cos θ)), one shadow ray each:
///   S_L ≈ (2 / (1 + cos θ)) · (1/N) Σ_j V_j (k_d · albedo (n·ω_j)⁺ + k_s (n·h_j)^s [n·ω_j > 0]),
/// unbiased (Ω / (π sin²θ) = 2 / (1 + cos θ)); as θ → 0 it is the hard light's term.
/// A hit inside a sphere light sees it as a hard light at its centre. Hard lights trace
/// one ray whatever shadow_samples is.
///
/// The ambient term A. With the sky off (sky.intensity = 0) it is today's
///   A = ambient · AO, AO = 1 − (occluded rays)/M
/// over M = render.ambient_occlusion cosine-weighted rays of length ao_distance
/// (Zhukov et al. 1998), 1 when M = 0. With the sky on, the same rays are the sky's
/// visibility: the sky's radiance is L(ω) = I · (g + (c − g)(1 + ω_y)/2) (I the
/// intensity, c the color, g the ground color, c when absent), and
///   A = (1/π) ∫_H L(ω) V(ω) (n·ω) dω
///     = I · ((c + g)/2 + (c − g) n_y / 3) − (1/M) Σ_k L(ω_k) (1 − V_k)
/// with ω_k cosine-weighted (pdf (n·ω)/π): the unoccluded integral is analytic
/// (∫_H ω (n·ω) dω = 2π n / 3) and the rays estimate only what occluders take away (a
/// control variate: unbiased, no noise on open surfaces). A ray that travels
/// ao_distance unoccluded sees the sky. material.ambient is then unused; an open
/// surface under a uniform sky of intensity a looks as ambient = a did.
///
/// Samples. Shadow and sky directions come from the R2 low-discrepancy sequence
/// (sampling.h) at index sample · N + j, shifted per pixel, light and purpose by
/// random01(seed, pixel, 0, index): a pixel's samples together cover the cone or
/// hemisphere evenly, and every number derives from (seed, pixel, sample, index). The
/// AO rays with the sky off keep their original per-ray hashes (bitwise the old pictures).
///
/// Ray offset. Shadow, sky and AO rays start 2 voxels + hit.surfaceError above the hit
/// along n. 2 voxels is the volume's trilinear error band, which the marcher must leave
/// before it looks for a crossing. A refined hit lies on the analytic surface, which can
/// be up to the refine window (2 voxels) inside or outside the volume's surface that the
/// shadow rays are traced through; the renderer records how far refinement moved the hit
/// (surfaceError), so the rays start as far outside the volume's surface as unrefined
/// ones do (surfaceError is 0 on unrefined hits: their offset is unchanged). In direct mode shadow
/// rays march the same analytic estimate as the hit (exact to 1/100 voxel); the offset
/// stays 2 voxels of the direct tracer, well above that tolerance and the march's
/// 1/10-voxel minimum step.

#include "core/params.h"
#include "render/color.h"
#include "render/ray.h"

#include <cstdint>
#include <vector>

namespace hamilton::render {

struct ShadeResult {
    Vec3f color;    ///< linear RGB, not premultiplied: ambientSeen + lightSeen
    Vec3f albedo;
    /// The two stochastic terms of color, each as the occlusion rays saw it (seen) and
    /// as it would be with every ray open (open), from the same directions: the ambient
    /// (sky or AO) term and the sum of the lights' terms. seen / open is a visibility in
    /// [0, 1] free of albedo and shading, which the denoiser (denoise.h) filters.
    Vec3f ambientOpen, ambientSeen, lightOpen, lightSeen;
};

/// Counts of secondary rays (per thread, summed by the renderer).
struct ShadeCounters {
    std::size_t shadowRays = 0;
    std::size_t aoRays = 0;     ///< AO or sky rays
};

class Shader {
public:
    explicit Shader(const FrameParams& params);

    /// The occlusion rays of one hit (occlusionRays) and their answers, per slot:
    /// kNoRay (the slot adds nothing: below the horizon, or the light is skipped),
    /// kOpen (lit; shadows off leave a slot open untraced), kOccluded, or kToTrace.
    static constexpr signed char kNoRay = -1, kOpen = 0, kOccluded = 1, kToTrace = 2;
    struct Occlusion {
        const Ray* rays;            ///< occlusionSlots() rays (directions also where not traced)
        const float* tMax;          ///< their ends
        const signed char* answers; ///< occlusionSlots() answers
    };

    /// The surface color at the hit; `pixel` and `sample` seed the shadow, sky and AO
    /// rays. `traced`, when given, holds the hit's occlusion rays with their answers,
    /// e.g. traced in packets; a slot still at kToTrace is traced here. Without it shade
    /// makes and traces them itself: the same rays, so the same color, bitwise.
    ShadeResult shade(const Hit& hit, const Ray& ray, const Tracer& tracer, Tracer::Context& ctx,
                      std::uint64_t pixel, int sample, ShadeCounters* counters,
                      const Occlusion* traced = nullptr) const;

    std::size_t lightCount() const { return mLights.size(); }
    /// Sky or AO rays per hit.
    int aoRays() const { return mAoRays; }
    /// Shadow rays per hit over every light (a hard light traces one).
    int shadowRaysPerHit() const
    {
        return mShadows ? int(mHardLights) + int(mLights.size() - mHardLights) * mShadowSamples : 0;
    }

    /// The slots of occlusionRays: shadow_samples per light, then the sky or AO rays.
    std::size_t occlusionSlots() const { return mLights.size() * std::size_t(mShadowSamples) + std::size_t(mAoRays); }
    /// The first AO or sky slot (the slots before it are shadow rays).
    std::size_t firstAoSlot() const { return mLights.size() * std::size_t(mShadowSamples); }

    /// True for the shadow slot of a hard light: the rays of neighbouring pixels head
    /// for one point or along one direction, and Embree packets of them trace faster
    /// than one ray at a time. Soft-light and sky rays scatter: in packets of 8 they
    /// were slower than alone (docs/DESIGN.md §6).
    bool isCoherent(std::size_t slot) const
    {
        const std::size_t perLight = std::size_t(mShadowSamples);
        return slot < firstAoSlot() && slot % perLight == 0 && mLights[slot / perLight].isHard;
    }
    /// True when some slot isCoherent.
    bool hasCoherentSlots() const { return mShadows && mHardLights > 0; }

    /// Every occlusion ray shade() needs for `hit` (camera sample `sample` of `pixel`),
    /// in a fixed layout: shadow ray j of light l in slot l · shadow_samples + j (a hard
    /// light's one ray in j = 0), then sky or AO ray k in firstAoSlot() + k. Each slot
    /// gets its ray over [0, tMax] and its answer: kToTrace, or kNoRay / kOpen where no
    /// ray is traced. `voxelSize`: the tracer's.
    void occlusionRays(const Hit& hit, float voxelSize, std::uint64_t pixel, int sample, Ray* rays, float* tMax,
                       signed char* answers) const;

    /// Shadow ray j of light `light` from the hit for camera sample `sample` of `pixel`,
    /// over [0, *tMax]; false when it traces none (shadows off, or the light's whole
    /// cone lies below the surface, or this direction does). `voxelSize`: the tracer's.
    bool shadowRay(const Hit& hit, std::size_t light, float voxelSize, std::uint64_t pixel, int sample, int j,
                   Ray* ray, float* tMax) const;

    /// The albedo of hits (color.h).
    const Coloring& coloring() const { return mColoring; }

    /// The sky's radiance towards direction w (unit), linear RGB; zero when off.
    Vec3f skyRadiance(const Vec3f& w) const;
    /// (1/π) ∫_H(n) L(ω) (n·ω) dω: the unoccluded sky's ambient term at normal n.
    Vec3f skyIrradiance(const Vec3f& n) const;

private:
    struct Light;
    /// Unit vector and distance from p to the light's centre (infinite for a directional
    /// light); false when a point light sits at p.
    static bool towards(const Light& light, const Vec3f& p, Vec3f* l, float* distance);
    /// The cone of a soft light seen from p: cos of its half-angle (1: a hard light).
    float coneCos(const Light& light, float distance) const;
    /// towards() and coneCos() of `light` from p; false when it lights nothing at p
    /// with normal n (at its centre, or its whole cone below the surface).
    bool reaches(const Light& light, const Vec3f& p, const Vec3f& n, Vec3f* l, float* distance, float* cosMax) const;
    /// Direction j of the light's cone for this sample, and the distance to the light
    /// along it.
    void coneDirection(const Light& light, std::size_t index, const Vec3f& axis, float distance, float cosMax,
                       std::uint64_t pixel, int sample, int j, Vec3f* w, float* t) const;
    /// Secondary rays' offset along n, world units (see the header).
    static float offsetFor(const Hit& hit, float voxelSize) { return 2.0f * voxelSize + hit.surfaceError; }
    /// The Blinn-Phong term of a direction l (unit, n·l > 0).
    Vec3f lit(const Vec3f& n, const Vec3f& v, const Vec3f& l, const Vec3f& albedo) const;

    struct Light {
        bool isPoint;
        Vec3f position;   ///< point lights
        Vec3f toLight;    ///< directional lights: unit vector towards the light
        Vec3f radiance;   ///< color · intensity
        float radius;     ///< point lights, world units
        float cosHalfAngle; ///< directional lights: cos(angle / 2); 1: hard
        bool isHard;        ///< radius 0 or angle 0: one shadow ray
    };
    std::vector<Light> mLights;
    std::size_t mHardLights = 0;
    Coloring mColoring;
    float mDiffuse, mSpecular, mShininess, mAmbient;
    bool mShadows;
    int mAoRays;
    float mAoDistance;
    int mSeed; ///< render.seed (sampling.h)
    int mShadowSamples;
    bool mSky;
    Vec3f mSkyUp, mSkyDown; ///< I·c and I·g
};

} // namespace hamilton::render
