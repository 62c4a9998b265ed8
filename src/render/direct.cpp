#include "render/direct.h"

#include "util/error.h"
#include "fractal/julia.h"

#include <algorithm>
#include <cmath>
#include <x86intrin.h>

namespace hamilton::render {

namespace {
constexpr double kSafety = 0.9;        ///< κ, on d − ε (distance mode)
constexpr double kEscapeSafety = 0.45; ///< κ_e, on the escape-mode s (direct.h)
constexpr double kMinStep = 0.1;   ///< voxels
constexpr double kBracket = 0.01;  ///< voxels
constexpr double kResidual = 0.005; ///< voxels

/// True when every orbit from |z₀| = r provably passes the bailout within the
/// iteration limit: r_{n+1} = r_n^k − |c| bounds |z_{n+1}| from below while r_n > r_b.
bool escapesInTime(const FractalParams& f, double r)
{
    const double c = norm(f.c);
    const int k = f.formula == Formula::Z2 ? 2 : 3;
    for (int n = 0; n < f.maxIterations; ++n) {
        const double next = std::pow(r, k) - c;
        if (next <= r) return false; // not provably growing
        r = next;
        if (r > f.bailout) return true;
    }
    return false;
}

/// r_N of the header: the smallest radius that escapes in time (bisection).
double escapeRadius(const FractalParams& f)
{
    double lo = 0.0, hi = 2.0 + norm(f.c) + std::max(f.bailout, 1.0);
    for (int i = 0; i < 100; ++i) {
        const double m = 0.5 * (lo + hi);
        (escapesInTime(f, m) ? hi : lo) = m;
    }
    return hi;
}
} // namespace

DirectTracer::DirectTracer(const FractalParams& fractal, const VolumeParams& volume)
    : mFractal(fractal), mVoxelSize(volume.voxelSize), mEpsilon(fractal.epsilonFor(volume.voxelSize)),
      mBoundsMin(volume.boundsMin), mBoundsMax(volume.boundsMax)
{
    if (!(mVoxelSize > 0) || !std::isfinite(mVoxelSize))
        throw ValueError("render: direct mode needs a positive voxel size, got " +
                         std::to_string(mVoxelSize));
    mEscape = fractal.surface == SurfaceMode::Escape;
    mStepFactor = mEscape ? kEscapeSafety : kSafety;
    mRadius = mEscape ? escapeRadius(fractal) + 2.0 * mVoxelSize
                      : escapeRadius(fractal) + 8.0 * mEpsilon + 2.0 * mVoxelSize;
}

double DirectTracer::signedValue(const Vec3d& p) const
{
    if (mEscape) return fractal::escapeDistance(mFractal, p);
    const fractal::JuliaSample s = fractal::sample(mFractal, p);
    return std::max(s.distance, 0.0) - mEpsilon;
}

bool DirectTracer::march(const Ray& ray, double tMin, double tMax, double* tHit) const
{
    const Vec3d o(ray.origin), d(ray.direction);
    // Clip to the bounding sphere |o + t d| ≤ R.
    const double b = dot(o, d), c = dot(o, o) - mRadius * mRadius;
    const double disc = b * b - c;
    if (disc < 0) return false;
    const double root = std::sqrt(disc);
    double t = std::max(double(tMin), -b - root);
    double t1 = std::min(double(tMax), -b + root);
    // and to the volume's bounds (slabs)
    for (int a = 0; a < 3; ++a) {
        const double inv = 1.0 / d[a];
        double ta = (mBoundsMin[a] - o[a]) * inv, tb = (mBoundsMax[a] - o[a]) * inv;
        if (ta > tb) std::swap(ta, tb);
        if (!(ta <= tb)) return false; // NaN: an axis-parallel ray on a slab plane
        t = std::max(t, ta);
        t1 = std::min(t1, tb);
    }
    if (t > t1) return false;
    double s = signedValue(o + d * t);
    if (s <= 0) {
        *tHit = t;
        return true;
    }
    const double minStep = kMinStep * mVoxelSize;
    while (t < t1) {
        const double tn = std::min(t + std::max(mStepFactor * s, minStep), t1);
        const double sn = signedValue(o + d * tn);
        if (sn <= 0) {
            *tHit = bisect(o, d, t, tn);
            return true;
        }
        t = tn;
        s = sn;
    }
    return false;
}

double DirectTracer::bisect(const Vec3d& o, const Vec3d& d, double a, double b) const
{
    // s(a) > 0 ≥ s(b). Bisection: s jumps where points stop escaping, so no secant steps.
    while (b - a > kBracket * mVoxelSize) {
        const double m = 0.5 * (a + b);
        const double sm = signedValue(o + d * m);
        if (std::fabs(sm) < kResidual * mVoxelSize) return m;
        (sm <= 0 ? b : a) = m;
    }
    return 0.5 * (a + b);
}

void DirectTracer::fillHit(const Ray& ray, double t, Hit* hit) const
{
    const Vec3d p = Vec3d(ray.origin) + Vec3d(ray.direction) * t;
    const double h = 0.5 * mVoxelSize;
    const Vec3d g(signedValue(p + Vec3d(h, 0, 0)) - signedValue(p - Vec3d(h, 0, 0)),
                  signedValue(p + Vec3d(0, h, 0)) - signedValue(p - Vec3d(0, h, 0)),
                  signedValue(p + Vec3d(0, 0, h)) - signedValue(p - Vec3d(0, 0, h)));
    const double len = length(g);
    hit->t = float(t);
    hit->position = Vec3f(p);
    hit->normal = len > 0 ? Vec3f(g / len) : -ray.direction;
    const fractal::JuliaSample s = mEscape ? fractal::iterateEscape(fractal::slicePoint(mFractal, p), mFractal)
                                           : fractal::sample(mFractal, p);
    hit->iterations = float(s.smoothIterations);
}

bool DirectTracer::refine(const Ray& ray, double window, Hit* hit) const
{
    const Vec3d o(ray.origin), d(ray.direction);
    const double a = std::max(0.0, double(hit->t) - window), b = double(hit->t) + window;
    if (!(signedValue(o + d * a) > 0) || signedValue(o + d * b) > 0) return false;
    fillHit(ray, bisect(o, d, a, b), hit);
    return true;
}

bool DirectTracer::intersect(Context& ctx, const Ray& ray, float tMin, float tMax, Hit* hit) const
{
    const unsigned long long c0 = ctx.counters.timing ? __rdtsc() : 0;
    double t;
    const bool found = march(ray, tMin, tMax, &t);
    if (found) fillHit(ray, t, hit);
    if (ctx.counters.timing) {
        const unsigned long long c = __rdtsc() - c0;
        ctx.counters.marchCycles += c;
        ctx.counters.traceCycles += c;
    }
    return found;
}

bool DirectTracer::isOccluded(Context& ctx, const Ray& ray, float tMin, float tMax) const
{
    const unsigned long long c0 = ctx.counters.timing ? __rdtsc() : 0;
    double t;
    const bool found = march(ray, tMin, tMax, &t);
    if (ctx.counters.timing) {
        const unsigned long long c = __rdtsc() - c0;
        ctx.counters.marchCycles += c;
        ctx.counters.traceCycles += c;
    }
    return found;
}

bool DirectTracer::isInside(Context&, const Vec3f& p) const { return signedValue(Vec3d(p)) < 0; }

} // namespace hamilton::render
