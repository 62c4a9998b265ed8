#include "render/shading.h"

#include "core/validate.h"

#include "util/error.h"
#include "render/sampling.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hamilton::render {

namespace {
/// random01 indices of the per-pixel shifts of the R2 sequences (sample 0): far above
/// the per-sample indices (0–1 pixel jitter, 2–3 lens, 16–2063 AO rays).
constexpr int kLightShiftIndex = 0x100000; ///< + 2 · light
constexpr int kSkyShiftIndex = 0x200000;
}

Shader::Shader(const FrameParams& p)
    : mColoring(p), mDiffuse(float(p.material.diffuse)),
      mSpecular(float(p.material.specular)), mShininess(float(p.material.shininess)),
      mAmbient(float(p.material.ambient)),
      mShadows(p.render.shadows), mAoRays(p.render.ambientOcclusion),
      mAoDistance(float(p.render.aoDistance)), mSeed(p.render.seed), mShadowSamples(p.render.shadowSamples),
      mSky(p.sky.intensity > 0), mSkyUp(p.sky.color * p.sky.intensity),
      mSkyDown((p.sky.hasGround ? p.sky.ground : p.sky.color) * p.sky.intensity)
{
    if (mAoRays < 0)
        throw ValueError("render.ambient_occlusion: expected a ray count ≥ 0, got " +
                         std::to_string(mAoRays));
    if (mAoRays > 0 && !(mAoDistance > 0))
        throw ValueError("render.ao_distance: expected a positive distance, got " +
                         std::to_string(mAoDistance));
    if (mShadowSamples < 1)
        throw ValueError("render.shadow_samples: expected at least 1 ray, got " + std::to_string(mShadowSamples));
    if (!(p.sky.intensity >= 0) || !std::isfinite(p.sky.intensity))
        throw ValueError("sky.intensity: expected a finite value ≥ 0, got " + std::to_string(p.sky.intensity));
    for (const LightParams& l : p.lights) {
        if (const std::optional<Problem> problem = lightProblem(l, int(mLights.size())))
            throw ValueError(problem->message);
        const std::string name = "light[" + std::to_string(mLights.size()) + "]";
        if (!(l.radius >= 0) || !std::isfinite(l.radius))
            throw ValueError(name + ".radius: expected a radius ≥ 0, got " + std::to_string(l.radius));
        if (!(l.angle >= 0 && l.angle <= 90))
            throw ValueError(name + ".angle: expected degrees in [0, 90], got " + std::to_string(l.angle));
        Light light;
        light.isPoint = l.type == LightType::Point;
        light.position = Vec3f(l.position);
        if (!light.isPoint) {
            const double len = length(l.direction);
            light.toLight = Vec3f(-l.direction / len);
        }
        light.radiance = Vec3f(l.color * l.intensity);
        light.radius = light.isPoint ? float(l.radius) : 0.0f;
        light.cosHalfAngle = light.isPoint ? 1.0f : float(std::cos(0.5 * l.angle * M_PI / 180.0));
        light.isHard = light.isPoint ? !(light.radius > 0) : !(light.cosHalfAngle < 1.0f);
        if (light.isHard) ++mHardLights;
        mLights.push_back(light);
    }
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

float Shader::coneCos(const Light& light, float distance) const
{
    if (!light.isPoint) return light.cosHalfAngle;
    if (!(light.radius > 0) || distance <= light.radius) return 1.0f; // inside: its centre
    const float s = light.radius / distance;
    return std::sqrt(std::max(0.0f, 1.0f - s * s));
}

bool Shader::reaches(const Light& light, const Vec3f& p, const Vec3f& n, Vec3f* l, float* distance,
                     float* cosMax) const
{
    if (!towards(light, p, l, distance)) return false;
    *cosMax = coneCos(light, *distance);
    // The whole cone below the surface (a hard light: n·l ≤ 0, facing away): no light,
    // no shadow ray needed.
    const float sinMax = std::sqrt(std::max(0.0f, 1.0f - *cosMax * *cosMax));
    return dot(n, *l) > -sinMax;
}

void Shader::coneDirection(const Light& light, std::size_t index, const Vec3f& axis, float distance, float cosMax,
                           std::uint64_t pixel, int sample, int j, Vec3f* w, float* t) const
{
    float u1, u2;
    const int shift = kLightShiftIndex + 2 * int(index);
    r2Point(std::uint32_t(sample) * std::uint32_t(mShadowSamples) + std::uint32_t(j),
            random01(mSeed, pixel, 0, shift), random01(mSeed, pixel, 0, shift + 1), &u1, &u2);
    *w = uniformCone(axis, cosMax, u1, u2);
    if (!light.isPoint) {
        *t = std::numeric_limits<float>::infinity();
        return;
    }
    // The near intersection with the sphere: t = D cos γ − √(R² − D² sin² γ).
    const float c = dot(*w, axis);
    const float disc = light.radius * light.radius - distance * distance * std::max(0.0f, 1.0f - c * c);
    *t = distance * c - std::sqrt(std::max(0.0f, disc));
}

bool Shader::shadowRay(const Hit& hit, std::size_t light, float voxelSize, std::uint64_t pixel, int sample, int j,
                       Ray* ray, float* tMax) const
{
    Vec3f l;
    float distance;
    if (!mShadows || !towards(mLights[light], hit.position, &l, &distance)) return false;
    const float cosMax = coneCos(mLights[light], distance);
    const float offset = offsetFor(hit, voxelSize);
    if (cosMax >= 1.0f) { // a hard light
        if (dot(hit.normal, l) <= 0.0f) return false;
        *ray = Ray{hit.position + hit.normal * offset, l};
        *tMax = distance - offset;
        return true;
    }
    Vec3f w;
    float t;
    coneDirection(mLights[light], light, l, distance, cosMax, pixel, sample, j, &w, &t);
    if (dot(hit.normal, w) <= 0.0f) return false;
    *ray = Ray{hit.position + hit.normal * offset, w};
    *tMax = t - offset;
    return true;
}

Vec3f Shader::skyRadiance(const Vec3f& w) const
{
    if (!mSky) return Vec3f(0, 0, 0);
    const float up = 0.5f * (1.0f + w.y);
    return mSkyDown + (mSkyUp - mSkyDown) * up;
}

Vec3f Shader::skyIrradiance(const Vec3f& n) const
{
    if (!mSky) return Vec3f(0, 0, 0);
    return (mSkyUp + mSkyDown) * 0.5f + (mSkyUp - mSkyDown) * (n.y / 3.0f);
}

Vec3f Shader::lit(const Vec3f& n, const Vec3f& v, const Vec3f& l, const Vec3f& albedo) const
{
    const float nl = dot(n, l);
    const Vec3f hv = v + l;
    const float hlen = length(hv);
    const float nh = hlen > 0 ? std::max(0.0f, dot(n, hv / hlen)) : 0.0f;
    const float spec = mSpecular > 0 ? mSpecular * std::pow(nh, mShininess) : 0.0f;
    return albedo * (mDiffuse * nl) + Vec3f(spec, spec, spec);
}

void Shader::occlusionRays(const Hit& hit, float voxelSize, std::uint64_t pixel, int sample, Ray* rays, float* tMax,
                           signed char* answers) const
{
    const Vec3f n = hit.normal;
    const float rayOffset = offsetFor(hit, voxelSize);
    const std::size_t lights = mLights.size(), perLight = std::size_t(mShadowSamples);
    for (std::size_t li = 0; li < lights; ++li) {
        Ray* r = rays + li * perLight;
        float* m = tMax + li * perLight;
        signed char* a = answers + li * perLight;
        std::fill(a, a + perLight, kNoRay);
        const Light& light = mLights[li];
        Vec3f l;
        float distance, cosMax;
        if (!reaches(light, hit.position, n, &l, &distance, &cosMax)) continue;
        if (cosMax < 1.0f) {
            // A soft light: N directions over its cone (see the header).
            for (std::size_t j = 0; j < perLight; ++j) {
                Vec3f w;
                float t;
                coneDirection(light, li, l, distance, cosMax, pixel, sample, int(j), &w, &t);
                if (dot(n, w) <= 0.0f) continue;
                r[j] = Ray{hit.position + n * rayOffset, w};
                m[j] = t - rayOffset;
                a[j] = mShadows ? kToTrace : kOpen;
            }
            continue;
        }
        // A hard light: lit unless its one shadow ray (shade takes its direction l,
        // not the slot's ray) is occluded; always a ray here, n·l > 0.
        a[0] = kOpen;
        if (mShadows && shadowRay(hit, li, voxelSize, pixel, sample, 0, &r[0], &m[0])) a[0] = kToTrace;
    }
    if (mAoRays <= 0) return;
    Ray* r = rays + lights * perLight;
    float* m = tMax + lights * perLight;
    signed char* a = answers + lights * perLight;
    const Vec3f origin = hit.position + n * rayOffset; // as shadowRay's
    const float sx = mSky ? random01(mSeed, pixel, 0, kSkyShiftIndex) : 0.0f;
    const float sy = mSky ? random01(mSeed, pixel, 0, kSkyShiftIndex + 1) : 0.0f;
    for (int k = 0; k < mAoRays; ++k) {
        float u1, u2;
        if (mSky) {
            r2Point(std::uint32_t(sample) * std::uint32_t(mAoRays) + std::uint32_t(k), sx, sy, &u1, &u2);
        } else {
            u1 = random01(mSeed, pixel, sample, 2 * k + 16);
            u2 = random01(mSeed, pixel, sample, 2 * k + 17);
        }
        r[k] = Ray{origin, cosineHemisphere(n, u1, u2)};
        m[k] = mAoDistance;
        a[k] = kToTrace;
    }
}

ShadeResult Shader::shade(const Hit& hit, const Ray& ray, const Tracer& tracer, Tracer::Context& ctx,
                          std::uint64_t pixel, int sample, ShadeCounters* counters, const Occlusion* traced) const
{
    const std::size_t firstAo = firstAoSlot();
    if (!traced) {
        const std::size_t slots = occlusionSlots();
        // The occlusion rays made here (on the stack when they are few), traced below.
        constexpr std::size_t kLocal = 16;
        Ray localRays[kLocal];
        float localMax[kLocal];
        signed char localAnswers[kLocal];
        std::vector<Ray> heapRays;
        std::vector<float> heapMax;
        std::vector<signed char> heapAnswers;
        Ray* r = localRays;
        float* m = localMax;
        signed char* answers = localAnswers;
        if (slots > kLocal) {
            heapRays.resize(slots);
            heapMax.resize(slots);
            heapAnswers.resize(slots);
            r = heapRays.data();
            m = heapMax.data();
            answers = heapAnswers.data();
        }
        occlusionRays(hit, tracer.voxelSize(), pixel, sample, r, m, answers);
        const Occlusion own{r, m, answers};
        return shade(hit, ray, tracer, ctx, pixel, sample, counters, &own);
    }
    const Ray* rays = traced->rays;
    // The answer of slot i, traced here if the caller has not (each slot is asked once).
    const auto answer = [&](std::size_t i) {
        const signed char a = traced->answers[i];
        if (a != kToTrace) return a;
        if (counters) ++(i >= firstAo ? counters->aoRays : counters->shadowRays);
        return tracer.isOccluded(ctx, rays[i], 0.0f, traced->tMax[i]) ? kOccluded : kOpen;
    };

    const Vec3f n = hit.normal;
    const Vec3f v = -ray.direction;
    const Vec3f albedo = mColoring.albedoAt(hit);
    ShadeResult result;
    result.albedo = albedo;
    if (mSky) {
        // The analytic open-sky term less what the occluders hide (see the header).
        const Vec3f open = skyIrradiance(n);
        Vec3f ambient = open;
        if (mAoRays > 0) {
            Vec3f hidden(0, 0, 0);
            for (int k = 0; k < mAoRays; ++k)
                if (answer(firstAo + std::size_t(k)) == kOccluded)
                    hidden += skyRadiance(rays[firstAo + std::size_t(k)].direction);
            ambient -= hidden / float(mAoRays);
            ambient = Vec3f(std::max(0.0f, ambient.x), std::max(0.0f, ambient.y), std::max(0.0f, ambient.z));
        }
        result.ambientOpen = albedo * open;
        result.ambientSeen = albedo * ambient;
    } else {
        float ao = 1.0f;
        if (mAoRays > 0) {
            int occluded = 0;
            for (int k = 0; k < mAoRays; ++k)
                if (answer(firstAo + std::size_t(k)) == kOccluded) ++occluded;
            ao = 1.0f - float(occluded) / float(mAoRays);
        }
        result.ambientOpen = albedo * mAmbient;
        result.ambientSeen = albedo * (mAmbient * ao);
    }

    const std::size_t perLight = std::size_t(mShadowSamples);
    for (std::size_t li = 0; li < mLights.size(); ++li) {
        const Light& light = mLights[li];
        const std::size_t first = li * perLight;
        const Ray* r = rays + first;
        Vec3f l;
        float distance, cosMax;
        if (!reaches(light, hit.position, n, &l, &distance, &cosMax)) continue;
        if (cosMax < 1.0f) {
            // A soft light: the mean over its N directions (see the header).
            Vec3f seen(0, 0, 0), open(0, 0, 0);
            for (std::size_t j = 0; j < perLight; ++j) {
                const signed char a = answer(first + j);
                if (a == kNoRay) continue;
                const Vec3f term = lit(n, v, r[j].direction, albedo);
                open += term;
                if (a == kOpen) seen += term;
            }
            const float scale = 2.0f / ((1.0f + cosMax) * float(mShadowSamples));
            result.lightSeen += light.radiance * (seen * scale);
            result.lightOpen += light.radiance * (open * scale);
            continue;
        }
        // A hard light: its one ray decides (n·l > 0 here: reaches).
        const Vec3f term = light.radiance * lit(n, v, l, albedo);
        result.lightOpen += term;
        if (answer(first) == kOpen) result.lightSeen += term; // else in shadow
    }
    result.color = result.ambientSeen + result.lightSeen;
    return result;
}

} // namespace hamilton::render
