#include "render/shading.h"

#include "core/validate.h"

#include "util/error.h"
#include "render/sampling.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hamilton::render {

namespace {
constexpr float kRayOffset = 2.0f; ///< voxels
}

Shader::Shader(const FrameParams& p)
    : mAlbedo(p.material.albedo), mDiffuse(float(p.material.diffuse)),
      mSpecular(float(p.material.specular)), mShininess(float(p.material.shininess)),
      mAmbient(float(p.material.ambient)), mMaxIterations(float(p.fractal.maxIterations)),
      mShadows(p.render.shadows), mAoRays(p.render.ambientOcclusion),
      mAoDistance(float(p.render.aoDistance)), mFrame(p.frame)
{
    if (mAoRays < 0)
        throw ValueError("render.ambient_occlusion: expected a ray count ≥ 0, got " +
                         std::to_string(mAoRays));
    if (mAoRays > 0 && !(mAoDistance > 0))
        throw ValueError("render.ao_distance: expected a positive distance, got " +
                         std::to_string(mAoDistance));
    for (const LightParams& l : p.lights) {
        if (const std::optional<Problem> problem = lightProblem(l, int(mLights.size())))
            throw ValueError(problem->message);
        Light light;
        light.isPoint = l.type == LightType::Point;
        light.position = Vec3f(l.position);
        if (!light.isPoint) {
            const double len = length(l.direction);
            light.toLight = Vec3f(-l.direction / len);
        }
        light.radiance = Vec3f(l.color * l.intensity);
        mLights.push_back(light);
    }
    if (p.material.colorMode == ColorMode::Palette)
        for (const Vec3d& c : p.material.palette) mPalette.emplace_back(c);
}

Vec3f Shader::albedoAt(float iterations) const
{
    if (mPalette.empty()) return mAlbedo;
    if (mPalette.size() == 1) return mPalette[0];
    const float u = std::clamp(iterations / std::max(mMaxIterations, 1.0f), 0.0f, 1.0f) *
                    float(mPalette.size() - 1);
    const std::size_t i = std::min(std::size_t(u), mPalette.size() - 2);
    const float f = u - float(i);
    return mPalette[i] * (1.0f - f) + mPalette[i + 1] * f;
}

bool Shader::towards(const Light& light, const Vec3f& p, Vec3f* l, float* distance)
{
    if (light.isPoint) {
        const Vec3f toLight = light.position - p;
        *distance = length(toLight);
        if (!(*distance > 0)) return false;
        *l = toLight / *distance;
    } else {
        *l = light.toLight;
        *distance = std::numeric_limits<float>::infinity();
    }
    return true;
}

bool Shader::shadowRay(const Hit& hit, std::size_t light, float voxelSize, Ray* ray, float* tMax) const
{
    Vec3f l;
    float distance;
    if (!mShadows || !towards(mLights[light], hit.position, &l, &distance) || dot(hit.normal, l) <= 0.0f)
        return false;
    const float offset = kRayOffset * voxelSize;
    *ray = Ray{hit.position + hit.normal * offset, l};
    *tMax = distance - offset;
    return true;
}

ShadeResult Shader::shade(const Hit& hit, const Ray& ray, const Tracer& tracer, Tracer::Context& ctx,
                          std::uint64_t pixel, int sample, ShadeCounters* counters,
                          const signed char* shadowed) const
{
    const Vec3f n = hit.normal;
    const Vec3f v = -ray.direction;
    const Vec3f albedo = albedoAt(hit.iterations);
    float ao = 1.0f;
    if (mAoRays > 0) {
        const float offset = kRayOffset * tracer.voxelSize();
        const Vec3f origin = hit.position + n * offset; // as shadowRay's
        int occluded = 0;
        for (int k = 0; k < mAoRays; ++k) {
            const float u1 = random01(mFrame, pixel, sample, 2 * k + 16);
            const float u2 = random01(mFrame, pixel, sample, 2 * k + 17);
            const Ray aoRay{origin, cosineHemisphere(n, u1, u2)};
            if (tracer.isOccluded(ctx, aoRay, 0.0f, mAoDistance)) ++occluded;
        }
        if (counters) counters->aoRays += std::size_t(mAoRays);
        ao = 1.0f - float(occluded) / float(mAoRays);
    }

    Vec3f color = albedo * (mAmbient * ao);
    for (std::size_t li = 0; li < mLights.size(); ++li) {
        const Light& light = mLights[li];
        Vec3f l;
        float distance;
        if (!towards(light, hit.position, &l, &distance)) continue;
        const float nl = dot(n, l);
        if (nl <= 0.0f) continue; // facing away: no light, no shadow ray needed
        if (mShadows) {
            if (shadowed && shadowed[li] >= 0) {
                if (shadowed[li]) continue;
            } else {
                Ray shadow;
                float tMax;
                if (shadowRay(hit, li, tracer.voxelSize(), &shadow, &tMax)) { // always, here: nl > 0
                    if (counters) ++counters->shadowRays;
                    if (tracer.isOccluded(ctx, shadow, 0.0f, tMax)) continue;
                }
            }
        }
        const Vec3f hv = v + l;
        const float hlen = length(hv);
        const float nh = hlen > 0 ? std::max(0.0f, dot(n, hv / hlen)) : 0.0f;
        const float spec = mSpecular > 0 ? mSpecular * std::pow(nh, mShininess) : 0.0f;
        color += light.radiance * (albedo * (mDiffuse * nl) + Vec3f(spec, spec, spec));
    }
    return {color, albedo};
}

} // namespace hamilton::render
