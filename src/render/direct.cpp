#include "render/direct.h"

#include "util/error.h"
#include "fractal/julia.h"

#include <immintrin.h>
#include <x86intrin.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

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

/// The orbits of four 4D points under z ← z² + c, as fractal::iterate computes them
/// (julia.h), in AVX2 lanes: the same operations in the same order, no FMA (the
/// scalar code of this file has none either), each lane frozen at its escape. So
/// every result is bitwise the scalar kernel's. Per lane: the steps taken (n of
/// iterate), whether it escaped, |z|² and |z′|² at the end.
__attribute__((target("avx2"))) void orbits4(const Quatd* z0, const Quatd& c, int maxIterations,
                                             double bailout2, int* steps, bool* escaped, double* zz, double* dd)
{
    __m256d zw = _mm256_set_pd(z0[3].w, z0[2].w, z0[1].w, z0[0].w);
    __m256d zx = _mm256_set_pd(z0[3].x, z0[2].x, z0[1].x, z0[0].x);
    __m256d zy = _mm256_set_pd(z0[3].y, z0[2].y, z0[1].y, z0[0].y);
    __m256d zz4 = _mm256_set_pd(z0[3].z, z0[2].z, z0[1].z, z0[0].z);
    __m256d dw = _mm256_set1_pd(1.0), dx = _mm256_setzero_pd(), dy = _mm256_setzero_pd(), dz = _mm256_setzero_pd();
    const __m256d cw = _mm256_set1_pd(c.w), cx = _mm256_set1_pd(c.x), cy = _mm256_set1_pd(c.y),
                  cz = _mm256_set1_pd(c.z), b2 = _mm256_set1_pd(bailout2);
    __m256d active = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
    __m256i n = _mm256_setzero_si256();
    const __m256i one = _mm256_set1_epi64x(1);
    const auto mul = _mm256_mul_pd;
    const auto add = _mm256_add_pd;
    const auto sub = _mm256_sub_pd;
    for (int k = 0; k < maxIterations && _mm256_movemask_pd(active); ++k) {
        // dz = (z + z) * dz (the Hamilton product of quat.h, in its order), z = square(z) + c.
        const __m256d aw = add(zw, zw), ax = add(zx, zx), ay = add(zy, zy), az = add(zz4, zz4);
        const __m256d ndw = sub(sub(sub(mul(aw, dw), mul(ax, dx)), mul(ay, dy)), mul(az, dz));
        const __m256d ndx = sub(add(add(mul(aw, dx), mul(ax, dw)), mul(ay, dz)), mul(az, dy));
        const __m256d ndy = add(add(sub(mul(aw, dy), mul(ax, dz)), mul(ay, dw)), mul(az, dx));
        const __m256d ndz = add(sub(add(mul(aw, dz), mul(ax, dy)), mul(ay, dx)), mul(az, dw));
        const __m256d w2 = add(zw, zw);
        const __m256d nzw = add(sub(sub(sub(mul(zw, zw), mul(zx, zx)), mul(zy, zy)), mul(zz4, zz4)), cw);
        const __m256d nzx = add(mul(w2, zx), cx), nzy = add(mul(w2, zy), cy), nzz = add(mul(w2, zz4), cz);
        zw = _mm256_blendv_pd(zw, nzw, active);
        zx = _mm256_blendv_pd(zx, nzx, active);
        zy = _mm256_blendv_pd(zy, nzy, active);
        zz4 = _mm256_blendv_pd(zz4, nzz, active);
        dw = _mm256_blendv_pd(dw, ndw, active);
        dx = _mm256_blendv_pd(dx, ndx, active);
        dy = _mm256_blendv_pd(dy, ndy, active);
        dz = _mm256_blendv_pd(dz, ndz, active);
        n = _mm256_add_epi64(n, _mm256_and_si256(_mm256_castpd_si256(active), one));
        const __m256d r2 = add(add(add(mul(zw, zw), mul(zx, zx)), mul(zy, zy)), mul(zz4, zz4));
        active = _mm256_andnot_pd(_mm256_cmp_pd(r2, b2, _CMP_GT_OQ), active);
    }
    const __m256d r2 = add(add(add(mul(zw, zw), mul(zx, zx)), mul(zy, zy)), mul(zz4, zz4));
    const __m256d d2 = add(add(add(mul(dw, dw), mul(dx, dx)), mul(dy, dy)), mul(dz, dz));
    alignas(32) std::int64_t nn[4];
    _mm256_store_si256(reinterpret_cast<__m256i*>(nn), n);
    _mm256_storeu_pd(zz, r2);
    _mm256_storeu_pd(dd, d2);
    const int act = _mm256_movemask_pd(active);
    for (int i = 0; i < 4; ++i) {
        steps[i] = int(nn[i]);
        escaped[i] = !((act >> i) & 1);
    }
}

/// True when this CPU runs orbits4 (AVX2).
bool hasAvx2()
{
    static const bool yes = __builtin_cpu_supports("avx2");
    return yes;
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
    mBatch = !mEscape && fractal.formula == Formula::Z2 && hasAvx2();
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

void DirectTracer::fillHit(const Ray& ray, double t, Hit* hit, bool* clamped) const
{
    const Vec3d p = Vec3d(ray.origin) + Vec3d(ray.direction) * t;
    const double h = 0.5 * mVoxelSize;
    double sv[6];
    const Vec3d q[6] = {p + Vec3d(h, 0, 0), p - Vec3d(h, 0, 0), p + Vec3d(0, h, 0), p - Vec3d(0, h, 0),
                        p + Vec3d(0, 0, h), p - Vec3d(0, 0, h)};
    for (int i = 0; i < 6; ++i) sv[i] = signedValue(q[i]);
    if (clamped) *clamped = !mEscape && std::any_of(sv, sv + 6, [&](double v) { return v == -mEpsilon; });
    const Vec3d g(sv[0] - sv[1], sv[2] - sv[3], sv[4] - sv[5]);
    const double len = length(g);
    hit->t = float(t);
    hit->position = Vec3f(p);
    hit->normal = len > 0 ? Vec3f(g / len) : -ray.direction;
    const fractal::JuliaSample s = mEscape ? fractal::iterateEscape(fractal::slicePoint(mFractal, p), mFractal)
                                           : fractal::sample(mFractal, p);
    hit->iterations = float(s.smoothIterations);
}

void DirectTracer::signedValues4(const Vec3d* p, int count, double* s, double* smooth) const
{
    if (!mBatch) {
        for (int i = 0; i < count; ++i) {
            s[i] = signedValue(p[i]);
            if (smooth) smooth[i] = fractal::sample(mFractal, p[i]).smoothIterations;
        }
        return;
    }
    Quatd z0[4];
    for (int i = 0; i < 4; ++i) z0[i] = fractal::slicePoint(mFractal, p[i < count ? i : 0]);
    int steps[4];
    bool escaped[4];
    double zz[4], dd[4];
    orbits4(z0, mFractal.c, mFractal.maxIterations, mFractal.bailout * mFractal.bailout, steps, escaped, zz, dd);
    for (int i = 0; i < count; ++i) {
        // fractal::iterate's epilogue and signedValue, expression for expression.
        const double zNorm = std::sqrt(zz[i]), dzNorm = std::sqrt(dd[i]);
        double distance = -1.0;
        if (escaped[i])
            distance = dzNorm > 0 ? 0.5 * zNorm * std::log(zNorm) / dzNorm : std::numeric_limits<double>::infinity();
        s[i] = std::max(distance, 0.0) - mEpsilon;
        if (smooth)
            smooth[i] = escaped[i] ? double(steps[i]) + 1.0 -
                                         std::log(std::log(zNorm) / std::log(mFractal.bailout)) / std::log(2.0)
                                   : double(mFractal.maxIterations) + 1.0;
    }
}

double DirectTracer::bisect4(const Vec3d& o, const Vec3d& d, double a, double b) const
{
    // bisect's steps two at a time: the midpoint and both quarter points in one batch,
    // the quarter point on the side the midpoint picks is the next step's midpoint.
    while (b - a > kBracket * mVoxelSize) {
        const double m = 0.5 * (a + b);
        const double ql = 0.5 * (a + m), qh = 0.5 * (m + b);
        const Vec3d p[3] = {o + d * m, o + d * ql, o + d * qh};
        double sv[3];
        signedValues4(p, 3, sv);
        if (std::fabs(sv[0]) < kResidual * mVoxelSize) return m;
        (sv[0] <= 0 ? b : a) = m;
        if (!(b - a > kBracket * mVoxelSize)) break;
        const double m2 = 0.5 * (a + b), s2 = sv[0] <= 0 ? sv[1] : sv[2];
        if (std::fabs(s2) < kResidual * mVoxelSize) return m2;
        (s2 <= 0 ? b : a) = m2;
    }
    return 0.5 * (a + b);
}

void DirectTracer::fillHit4(const Ray& ray, double t, Hit* hit, bool* clamped) const
{
    const Vec3d p = Vec3d(ray.origin) + Vec3d(ray.direction) * t;
    const double h = 0.5 * mVoxelSize;
    // fillHit's seven samples in two batches.
    const Vec3d q[8] = {p + Vec3d(h, 0, 0), p - Vec3d(h, 0, 0), p + Vec3d(0, h, 0), p - Vec3d(0, h, 0),
                        p + Vec3d(0, 0, h), p - Vec3d(0, 0, h), p, p};
    double sv[8], smooth[8];
    signedValues4(q, 4, sv);
    signedValues4(q + 4, 3, sv + 4, smooth + 4);
    *clamped = std::any_of(sv, sv + 6, [&](double v) { return v == -mEpsilon; });
    const Vec3d g(sv[0] - sv[1], sv[2] - sv[3], sv[4] - sv[5]);
    const double len = length(g);
    hit->t = float(t);
    hit->position = Vec3f(p);
    hit->normal = len > 0 ? Vec3f(g / len) : -ray.direction;
    hit->iterations = float(smooth[6]);
}

void DirectTracer::escapeValues4(const Vec3d* p, int count, double* e) const
{
    if (!mBatch) {
        for (int i = 0; i < count; ++i) e[i] = fractal::escapeDistance(mFractal, p[i]);
        return;
    }
    constexpr double freeze = 1e6; // iterateEscape's (kEscapeFreezeRadius)
    Quatd z0[4];
    for (int i = 0; i < 4; ++i) z0[i] = fractal::slicePoint(mFractal, p[i < count ? i : 0]);
    int steps[4];
    bool escaped[4];
    double zz[4], dd[4];
    orbits4(z0, mFractal.c, mFractal.maxIterations, freeze * freeze, steps, escaped, zz, dd);
    for (int i = 0; i < count; ++i) {
        // iterateEscape's epilogue, expression for expression.
        const double zNorm = std::sqrt(zz[i]), dzNorm = std::sqrt(dd[i]);
        const double v = zNorm * (std::log(zNorm) - std::log(mFractal.bailout)) / dzNorm;
        e[i] = std::isnan(v) ? -std::numeric_limits<double>::infinity() : v;
    }
}

bool DirectTracer::refine(const Ray& ray, double window, Hit* hit) const
{
    const Vec3d o(ray.origin), d(ray.direction);
    const double a = std::max(0.0, double(hit->t) - window), b = double(hit->t) + window;
    const Vec3f volumeNormal = hit->normal;
    bool clamped = false;
    if (!mBatch) {
        if (!(signedValue(o + d * a) > 0) || signedValue(o + d * b) > 0) return false;
        fillHit(ray, bisect(o, d, a, b), hit, &clamped);
    } else {
        // The same answers as the scalar path, four orbits at a time (orbits4).
        const Vec3d ends[2] = {o + d * a, o + d * b};
        double se[2];
        signedValues4(ends, 2, se);
        if (!(se[0] > 0) || se[1] > 0) return false;
        fillHit4(ray, bisect4(o, d, a, b), hit, &clamped);
    }
    // On ∂K_N (s jumps from −ε inside to d − ε > 0) the differences of s measure which
    // samples lie in K_N, not the surface's slope (direct.h): the normal is that of
    // the escape-mode value there, continuous across ∂K_N, else the volume's.
    if (clamped) {
        const Vec3d p(hit->position);
        const double h = 0.5 * mVoxelSize;
        const Vec3d q[6] = {p + Vec3d(h, 0, 0), p - Vec3d(h, 0, 0), p + Vec3d(0, h, 0),
                            p - Vec3d(0, h, 0), p + Vec3d(0, 0, h), p - Vec3d(0, 0, h)};
        double e[6];
        escapeValues4(q, 4, e);
        escapeValues4(q + 4, 2, e + 4);
        const Vec3d g(e[0] - e[1], e[2] - e[3], e[4] - e[5]);
        const double len = length(g);
        hit->normal = len > 0 && std::isfinite(len) ? Vec3f(g / len) : volumeNormal;
    }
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
