#pragma once
/// \file analytic_tracer.h
/// A Tracer over exact spheres (ray–sphere intersection in double precision) for the
/// shading tests: occlusion answers with no voxel error, so the light and sky
/// estimators can be held to their analytic values within their sampling error.

#include "render/ray.h"

#include <cmath>
#include <vector>

namespace hamilton::render::testing {

struct Sphere {
    Vec3d centre;
    double radius;
};

class SphereTracer final : public Tracer {
public:
    explicit SphereTracer(std::vector<Sphere> spheres, float voxel = 1e-3f) : mSpheres(std::move(spheres)), mVoxel(voxel) {}
    Context* newContext() const override { return new Context; }

    /// The smallest root t ∈ [tMin, tMax] of |o + t d − c| = r over all spheres.
    bool intersect(Context&, const Ray& ray, float tMin, float tMax, Hit* hit) const override
    {
        double best = INFINITY;
        const Sphere* which = nullptr;
        for (const Sphere& s : mSpheres) {
            const Vec3d o = Vec3d(ray.origin) - s.centre, d(ray.direction);
            const double b = dot(o, d), c = dot(o, o) - s.radius * s.radius, disc = b * b - c;
            if (disc < 0) continue;
            for (double t : {-b - std::sqrt(disc), -b + std::sqrt(disc)})
                if (t >= tMin && t <= tMax && t < best) {
                    best = t;
                    which = &s;
                }
        }
        if (!which) return false;
        hit->t = float(best);
        hit->position = ray.at(hit->t);
        hit->normal = Vec3f(normalize(Vec3d(hit->position) - which->centre));
        hit->iterations = 0;
        return true;
    }
    bool isOccluded(Context& ctx, const Ray& ray, float tMin, float tMax) const override
    {
        Hit h;
        return intersect(ctx, ray, tMin, tMax, &h);
    }
    bool isInside(Context&, const Vec3f& p) const override
    {
        for (const Sphere& s : mSpheres)
            if (length(Vec3d(p) - s.centre) < s.radius) return true;
        return false;
    }
    float voxelSize() const override { return mVoxel; }

private:
    std::vector<Sphere> mSpheres;
    float mVoxel;
};

} // namespace hamilton::render::testing
