#pragma once
/// \file ray.h
/// Rays, hits and the Tracer interface that the volume path (accelerator.h) and the
/// direct mode (direct.h) implement, so that camera, shading and output are shared.

#include "core/vec3.h"

#include <ostream>

namespace hamilton::render {

/// A ray o + t·d; `direction` is a unit vector, so t is a distance in world units.
struct Ray {
    Vec3f origin;
    Vec3f direction;

    Vec3f at(float t) const { return origin + direction * t; }
};

/// The first surface point along a ray.
struct Hit {
    float t = 0;            ///< distance along the ray, world units
    Vec3f position;         ///< world units
    Vec3f normal;           ///< world-space unit normal, facing out of the solid
    float iterations = 0;   ///< smooth escape count at the hit
    /// World units added to the secondary rays' offset (shading.h): on a refined hit, how
    /// far refinement moved it from the volume's surface, which shadow rays still cross.
    float surfaceError = 0;
};

inline std::ostream& operator<<(std::ostream& os, const Ray& r)
{
    return os << "Ray(" << r.origin << " + t " << r.direction << ')';
}
inline std::ostream& operator<<(std::ostream& os, const Hit& h)
{
    return os << "Hit(t " << h.t << ", p " << h.position << ", n " << h.normal << ", it "
              << h.iterations << ')';
}

/// Per-thread counters of a Tracer (cycles from the time-stamp counter when timing).
struct TraceCounters {
    bool timing = false;           ///< measure cycles (costs ~10 ns per box)
    unsigned long long marchCycles = 0;
    unsigned long long traceCycles = 0; ///< whole intersect/occluded calls, marching included
    unsigned boxes = 0;            ///< boxes marched (volume path)
    unsigned steps = 0;            ///< samples of s taken while marching
};

/// Finds surface hits along rays. Implementations are immutable after construction
/// and safe to call from many threads; per-thread state lives in the Context that
/// each thread (tile) creates with newContext().
class Tracer {
public:
    /// Per-thread scratch state (accessors, counters).
    class Context {
    public:
        virtual ~Context() = default;
        TraceCounters counters;
    };

    virtual ~Tracer() = default;
    virtual Context* newContext() const = 0;

    /// The first hit with t in [tMin, tMax]; false when there is none. `hit` gets
    /// the distance, position, normal and iteration count.
    virtual bool intersect(Context&, const Ray&, float tMin, float tMax, Hit* hit) const = 0;
    /// True when any surface point lies on the ray with t in [tMin, tMax].
    virtual bool isOccluded(Context&, const Ray&, float tMin, float tMax) const = 0;
    /// True when a point is inside the solid (s < 0).
    virtual bool isInside(Context&, const Vec3f& p) const = 0;
    /// The voxel size, world units: the scale of offsets for secondary rays.
    virtual float voxelSize() const = 0;
};

} // namespace hamilton::render
