#include "render/direct.h"

#include "util/check.h"
#include "util/cpu.h"
#include "util/error.h"
#include "fractal/formula.h"
#include "fractal/julia.h"
#include "util/lanes.h"

#include <immintrin.h>
#include <x86intrin.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace hamilton::render {

namespace {
constexpr double kSafety = 0.9;        ///< κ, on d − ε (distance mode)
constexpr double kEscapeSafety = 0.45; ///< κ_e, on the escape-mode s (direct.h)
constexpr double kMinStep = 0.1;   ///< voxels
constexpr double kBracket = 0.01;  ///< voxels
constexpr double kResidual = 0.005; ///< voxels

/// True when every orbit from |z₀| = r provably passes the bailout within the
/// iteration limit: r_{n+1} = r_n^k − |c| bounds |z_{n+1}| from below while r_n > r_b
/// (k the formula's degree: |f(z)| = |z|^k for every formula of formula.h).
bool escapesInTime(const FractalParams& f, double r)
{
    const double c = norm(f.c);
    const double k = fractal::formulaDegree(f);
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
    // Without polynomial growth (the hypercomplex functions) nothing escapes provably:
    // the sphere is no bound (the march keeps to the volume bounds).
    if (!fractal::formulaIsPolynomial(f)) return std::numeric_limits<double>::infinity();
    double lo = 0.0, hi = 2.0 + norm(f.c) + std::max(f.bailout, 1.0);
    for (int i = 0; i < 100; ++i) {
        const double m = 0.5 * (lo + hi);
        (escapesInTime(f, m) ? hi : lo) = m;
    }
    return hi;
}

/// N doubles as one number: the lane type the formulas' step (formula.h) runs on
/// (util/lanes.h). Its operators are GCC's vector extensions, not intrinsics, so they
/// inline into a function of any instruction set and compile to that set's registers
/// (ymm in orbits4, zmm in orbits8); each is one IEEE operation per lane, no FMA
/// (this file is compiled with -ffp-contract=off), so every lane is bitwise the
/// scalar kernel's.
template <int N>
using LaneVec = simd::Vec<double, N>;

/// The orbits of N 4D points under the formula `form`, as fractal::iterate computes
/// them (julia.h): the formula's own step on LaneVec<N>, the same operations in the
/// same order, each lane frozen at its escape. So every result is bitwise the scalar
/// kernel's. Per lane: the steps taken (n of iterate), whether it escaped, |z|² and
/// |z′|² at the end. Written once; orbits4 and orbits8 instantiate it per
/// instruction set.
template <typename Form, int N>
inline __attribute__((always_inline)) void orbitLanes(const Form& form, const Quatd* z0, const Quatd& c,
                                                      int maxIterations, double bailout2, int* steps,
                                                      bool* escaped, double* zz, double* dd)
{
    using V = LaneVec<N>;
    using Mask = typename V::MaskType::Raw;
    Quat<V> z(V(0.0), V(0.0), V(0.0), V(0.0));
    Quat<V> dz(V(form.derivativeStart()), V(0.0), V(0.0), V(0.0));
    const Quat<V> cq(V(c.w), V(c.x), V(c.y), V(c.z));
    for (int i = 0; i < N; ++i) {
        z.w.v[i] = z0[i].w;
        z.x.v[i] = z0[i].x;
        z.y.v[i] = z0[i].y;
        z.z.v[i] = z0[i].z;
    }
    Mask active = Mask{} - 1, n = Mask{}; // −1: the lane runs
    const V b2(bailout2);
    const auto anyActive = [&]() __attribute__((always_inline)) {
        long long any = 0;
        for (int i = 0; i < N; ++i) any |= active[i];
        return any != 0;
    };
    for (int k = 0; k < maxIterations && anyActive(); ++k) {
        Quat<V> nz = z, ndz = dz;
        form.step(nz, ndz, cq);
        z.w.v = active ? nz.w.v : z.w.v;
        z.x.v = active ? nz.x.v : z.x.v;
        z.y.v = active ? nz.y.v : z.y.v;
        z.z.v = active ? nz.z.v : z.z.v;
        dz.w.v = active ? ndz.w.v : dz.w.v;
        dz.x.v = active ? ndz.x.v : dz.x.v;
        dz.y.v = active ? ndz.y.v : dz.y.v;
        dz.z.v = active ? ndz.z.v : dz.z.v;
        n -= active;
        const V r2 = normSquared(z);
        active &= ~(r2.v > b2.v);
    }
    const V r2 = normSquared(z), d2 = normSquared(dz);
    for (int i = 0; i < N; ++i) {
        steps[i] = int(n[i]);
        escaped[i] = active[i] == 0;
        zz[i] = r2.v[i];
        dd[i] = d2.v[i];
    }
}

/// orbitLanes in AVX2: four lanes per register.
template <typename Form>
__attribute__((target("avx2"))) void orbits4(const Form& form, const Quatd* z0, const Quatd& c, int maxIterations,
                                             double bailout2, int* steps, bool* escaped, double* zz, double* dd)
{
    orbitLanes<Form, 4>(form, z0, c, maxIterations, bailout2, steps, escaped, zz, dd);
}

/// orbitLanes in AVX-512: eight lanes per register. On this project's CPUs (AMD
/// EPYC, Zen 4) a batch of eight costs what a batch of four does on AVX2.
template <typename Form>
__attribute__((target("avx512f"))) void orbits8(const Form& form, const Quatd* z0, const Quatd& c,
                                               int maxIterations, double bailout2, int* steps, bool* escaped,
                                               double* zz, double* dd)
{
    orbitLanes<Form, 8>(form, z0, c, maxIterations, bailout2, steps, escaped, zz, dd);
}

/// A hit's seven samples at p: ±h on each axis (the normal's central differences,
/// in fillHit's order), then p itself (its count).
void hitSamples(const Vec3d& p, double h, Vec3d* q)
{
    q[0] = p + Vec3d(h, 0, 0), q[1] = p - Vec3d(h, 0, 0), q[2] = p + Vec3d(0, h, 0);
    q[3] = p - Vec3d(0, h, 0), q[4] = p + Vec3d(0, 0, h), q[5] = p - Vec3d(0, 0, h);
    q[6] = p;
}

/// The normal of the escape-mode values e at a hit's six difference samples, or
/// `fallback` where that gradient vanishes or is not finite (refine's, direct.h).
Vec3f escapeNormal(const double* e, const Vec3f& fallback)
{
    const Vec3d g(e[0] - e[1], e[2] - e[3], e[4] - e[5]);
    const double len = length(g);
    return len > 0 && std::isfinite(len) ? Vec3f(g / len) : fallback;
}

/// The normal from a hit's six difference samples sv (±h on each axis, hitSamples'
/// order), or `fallback` where their gradient vanishes. Where a sample is not finite
/// the axis takes the one-sided difference of the other against the hit's own value,
/// 0 (the hit is the root): in escape mode an inside orbit of a high power underflows
/// to 0 within a step or two and reads −∞ (ln 0), which made the gradient ∞/∞ and the
/// normal NaN (written as 0: flat, unlit shading). Finite samples give the same bits
/// as before.
Vec3f differenceNormal(const double* sv, const Vec3f& fallback)
{
    Vec3d g(sv[0] - sv[1], sv[2] - sv[3], sv[4] - sv[5]);
    double len = length(g);
    if (!std::isfinite(len)) {
        for (int a = 0; a < 3; ++a) {
            const double plus = sv[2 * a], minus = sv[2 * a + 1];
            const bool fp = std::isfinite(plus), fm = std::isfinite(minus);
            g[a] = fp && fm ? plus - minus : fp ? 2 * plus : fm ? -2 * minus : 0.0;
        }
        len = length(g);
    }
    return len > 0 && std::isfinite(len) ? Vec3f(g / len) : fallback;
}
} // namespace

DirectTracer::DirectTracer(const FractalParams& fractal, const VolumeParams& volume, int maxLanes)
    : mFractal(inHamiltonConvention(fractal)), mVoxelSize(volume.voxelSize),
      mEpsilon(fractal.epsilonFor(volume.voxelSize)), mLogBailout(std::log(mFractal.bailout)), mLogDegree(std::log(fractal::formulaDegree(fractal))),
      mBoundsMin(volume.boundsMin), mBoundsMax(volume.boundsMax)
{
    if (!(mVoxelSize > 0) || !std::isfinite(mVoxelSize))
        throw ValueError("render: direct mode needs a positive voxel size, got " +
                         std::to_string(mVoxelSize));
    mEscape = fractal.surface == SurfaceMode::Escape;
    mStepFactor = mEscape ? kEscapeSafety : kSafety;
    const bool simdFormula = fractal::withFormula(fractal, [](const auto& form) { return form.kSimd; });
    // orbits4 needs AVX2, orbits8 AVX-512F (util/cpu.h).
    mBatch = maxLanes >= 4 && !mEscape && simdFormula && util::cpuFeatures().avx2;
    mLanes = mBatch && maxLanes >= 8 && util::cpuFeatures().avx512f ? 8 : 4;
    mRadius = mEscape ? escapeRadius(mFractal) + 2.0 * mVoxelSize
                      : escapeRadius(mFractal) + 8.0 * mEpsilon + 2.0 * mVoxelSize;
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
    Vec3d q[7];
    hitSamples(p, 0.5 * mVoxelSize, q);
    double sv[6];
    for (int i = 0; i < 6; ++i) sv[i] = signedValue(q[i]);
    if (clamped) *clamped = !mEscape && std::any_of(sv, sv + 6, [&](double v) { return v == -mEpsilon; });
    hit->t = float(t);
    hit->position = Vec3f(p);
    hit->normal = differenceNormal(sv, -ray.direction);
    const fractal::JuliaSample s = mEscape ? fractal::iterateEscape(fractal::slicePoint(mFractal, p), mFractal)
                                           : fractal::sample(mFractal, p);
    hit->iterations = float(s.smoothIterations);
}

void DirectTracer::orbits(const Vec3d* p, int count, double bailout2, int* steps, bool* escaped, double* zz,
                          double* dd) const
{
    // Up to 8 orbits: one AVX-512 batch, or AVX2 batches of four. The tail lanes
    // past `count` iterate lane 0's point; their answers are never read.
    HAMILTON_CHECK(count >= 1 && count <= 8);
    Quatd z0[8];
    for (int i = 0; i < 8; ++i) z0[i] = fractal::slicePoint(mFractal, p[i < count ? i : 0]);
    fractal::withFormula(mFractal, [&](const auto& form) {
        using Form = std::decay_t<decltype(form)>;
        if constexpr (Form::kSimd) {
            if (count > 4 && mLanes == 8) {
                orbits8(form, z0, mFractal.c, mFractal.maxIterations, bailout2, steps, escaped, zz, dd);
                return;
            }
            for (int first = 0; first < count; first += 4)
                orbits4(form, z0 + first, mFractal.c, mFractal.maxIterations, bailout2, steps + first,
                        escaped + first, zz + first, dd + first);
        } else {
            HAMILTON_CHECK(!"orbits: a formula without SIMD steps is never batched (mBatch)");
        }
    });
}

void DirectTracer::signedValues(const Vec3d* p, int count, double* s, double* smooth) const
{
    signedValues(p, count, s, smooth, 0xffu);
}

void DirectTracer::signedValues(const Vec3d* p, int count, double* s, double* smooth, unsigned smoothMask) const
{
    if (!mBatch) {
        for (int i = 0; i < count; ++i) {
            s[i] = signedValue(p[i]);
            if (smooth && ((smoothMask >> i) & 1u)) smooth[i] = fractal::sample(mFractal, p[i]).smoothIterations;
        }
        return;
    }
    int steps[8];
    bool escaped[8];
    double zz[8], dd[8];
    orbits(p, count, mFractal.bailout * mFractal.bailout, steps, escaped, zz, dd);
    for (int i = 0; i < count; ++i) {
        // fractal::iterate's epilogue and signedValue, expression for expression
        // (ln|z| once: the same call on the same value; ln R from the constructor,
        // the same call on the same value too).
        const double zNorm = std::sqrt(zz[i]), dzNorm = std::sqrt(dd[i]);
        double distance = -1.0;
        double logZ = 0.0;
        if (escaped[i]) {
            logZ = std::log(zNorm);
            distance = dzNorm > 0 ? 0.5 * zNorm * logZ / dzNorm : std::numeric_limits<double>::infinity();
        }
        s[i] = std::max(distance, 0.0) - mEpsilon;
        if (smooth && ((smoothMask >> i) & 1u))
            smooth[i] = escaped[i] ? double(steps[i]) + 1.0 - std::log(logZ / mLogBailout) / mLogDegree
                                   : double(mFractal.maxIterations) + 1.0;
    }
}

void DirectTracer::escapeValues(const Vec3d* p, int count, double* e) const
{
    if (!mBatch) {
        for (int i = 0; i < count; ++i) e[i] = fractal::escapeDistance(mFractal, p[i]);
        return;
    }
    const double freeze = fractal::escapeFreezeRadius(mFractal); // iterateEscape's
    int steps[8];
    bool escaped[8];
    double zz[8], dd[8];
    orbits(p, count, freeze * freeze, steps, escaped, zz, dd);
    for (int i = 0; i < count; ++i) {
        // iterateEscape's epilogue, expression for expression.
        const double zNorm = std::sqrt(zz[i]), dzNorm = std::sqrt(dd[i]);
        const double v = zNorm * (std::log(zNorm) - std::log(mFractal.bailout)) / dzNorm;
        e[i] = std::isnan(v) ? -std::numeric_limits<double>::infinity() : v;
    }
}

double DirectTracer::bisectBatch(const Vec3d& o, const Vec3d& d, double a, double b, int depth, const double* sv) const
{
    // bisect's steps, several levels per batch. A batch holds the midpoints of the
    // complete binary tree of `depth` levels below [a, b] (node 1 the midpoint, nodes
    // 2k and 2k + 1 those of its left and right halves, each computed as bisect
    // computes it from the same ends), so walking down it with bisect's tests takes
    // exactly bisect's steps. `sv` holds the first tree's values (from refine's batch).
    const double bracket = kBracket * mVoxelSize, residual = kResidual * mVoxelSize;
    double values[8];
    for (bool first = true;; first = false) {
        if (!first) {
            // Levels still to go by the bracket's width, at most what a batch holds.
            int need = 0;
            for (double w = b - a; w > bracket && need < 3; w *= 0.5) ++need;
            depth = std::max(1, std::min(need, mLanes == 8 ? 3 : 2));
            Vec3d p[7];
            double lo[8], hi[8], mid[8];
            lo[1] = a, hi[1] = b;
            const int nodes = (1 << depth) - 1;
            for (int k = 1; k <= nodes; ++k) {
                mid[k] = 0.5 * (lo[k] + hi[k]);
                p[k - 1] = o + d * mid[k];
                if (2 * k + 1 <= nodes) lo[2 * k] = lo[k], hi[2 * k] = mid[k], lo[2 * k + 1] = mid[k], hi[2 * k + 1] = hi[k];
            }
            signedValues(p, nodes, values);
            sv = values;
        }
        int node = 1;
        for (int level = 0; level < depth; ++level) {
            if (!(b - a > bracket)) return 0.5 * (a + b);
            const double m = 0.5 * (a + b);
            const double sm = sv[node - 1];
            if (std::fabs(sm) < residual) return m;
            if (sm <= 0) {
                b = m;
                node = 2 * node;
            } else {
                a = m;
                node = 2 * node + 1;
            }
        }
        if (!(b - a > bracket)) return 0.5 * (a + b);
    }
}


void DirectTracer::finishHitFromSamples(const Ray& ray, double t, const Vec3d& p, const double* sv, double smooth,
                                        Hit* hit, bool* clamped) const
{
    *clamped = std::any_of(sv, sv + 6, [&](double v) { return v == -mEpsilon; });
    hit->t = float(t);
    hit->position = Vec3f(p);
    hit->normal = differenceNormal(sv, -ray.direction);
    hit->iterations = float(smooth);
}

void DirectTracer::fillHitBatch(const Ray& ray, double t, Hit* hit, bool* clamped) const
{
    const Vec3d p = Vec3d(ray.origin) + Vec3d(ray.direction) * t;
    // fillHit's seven samples in one batch (two of four without AVX-512).
    Vec3d q[7];
    hitSamples(p, 0.5 * mVoxelSize, q);
    double sv[7], smooth[7];
    signedValues(q, 7, sv, smooth, 1u << 6); // the count of the hit itself only
    finishHitFromSamples(ray, t, p, sv, smooth[6], hit, clamped);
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
        // The same answers as the scalar path, in batches of orbits: the ends with
        // bisect's first levels (one level for four lanes, two for eight), speculatively.
        const int depth = mLanes == 8 ? 2 : 1;
        const double m = 0.5 * (a + b);
        const Vec3d p[5] = {o + d * a, o + d * b, o + d * m, o + d * (0.5 * (a + m)), o + d * (0.5 * (m + b))};
        double sv[5];
        signedValues(p, 2 + (1 << depth) - 1, sv);
        if (!(sv[0] > 0) || sv[1] > 0) return false;
        fillHitBatch(ray, bisectBatch(o, d, a, b, depth, sv + 2), hit, &clamped);
    }
    // On ∂K_N (s jumps from −ε inside to d − ε > 0) the differences of s measure which
    // samples lie in K_N, not the surface's slope (direct.h): the normal is that of
    // the escape-mode value there, continuous across ∂K_N, else the volume's.
    if (clamped) {
        Vec3d q[7];
        hitSamples(Vec3d(hit->position), 0.5 * mVoxelSize, q);
        double e[6];
        escapeValues(q, 6, e);
        hit->normal = escapeNormal(e, volumeNormal);
    }
    return true;
}

void DirectTracer::refineMany(const Ray* rays, const bool* found, int count, double window, Hit* hits,
                              bool* refined) const
{
    HAMILTON_CHECK(count >= 1 && count <= 8); // one packet's lanes
    // Fewer than four hits: each on its own (refine's speculative batches take fewer
    // passes for so few than the lockstep below).
    int hitCount = 0;
    for (int i = 0; i < count; ++i) hitCount += found[i];
    if (!mBatch || hitCount < 4) {
        for (int i = 0; i < count; ++i) refined[i] = found[i] && refine(rays[i], window, &hits[i]);
        return;
    }
    // Each lane is refine's scalar path, step for step, on its own ray: the ends, the
    // bisection, the seven samples, the escape-mode normal. Only the batches differ:
    // one point per hit per batch, so a batch's lanes are all useful.
    constexpr int kMax = 8;
    int lane[kMax];
    Vec3d o[kMax], d[kMax];
    double a[kMax], b[kMax];
    int n = 0;
    for (int i = 0; i < count; ++i) {
        refined[i] = false;
        if (!found[i]) continue;
        lane[n] = i;
        o[n] = Vec3d(rays[i].origin), d[n] = Vec3d(rays[i].direction);
        a[n] = std::max(0.0, double(hits[i].t) - window), b[n] = double(hits[i].t) + window;
        ++n;
    }
    // The ends, 2n points in one or two batches; kept are the lanes whose ends have
    // opposite signs (s(a) > 0 ≥ s(b)).
    {
        Vec3d p[2 * kMax];
        double s[2 * kMax];
        for (int k = 0; k < n; ++k) p[2 * k] = o[k] + d[k] * a[k], p[2 * k + 1] = o[k] + d[k] * b[k];
        for (int first = 0; first < 2 * n; first += kMax)
            signedValues(p + first, std::min(kMax, 2 * n - first), s + first);
        int kept = 0;
        for (int k = 0; k < n; ++k) {
            if (!(s[2 * k] > 0) || s[2 * k + 1] > 0) continue;
            lane[kept] = lane[k], o[kept] = o[k], d[kept] = d[k], a[kept] = a[k], b[kept] = b[k];
            ++kept;
        }
        n = kept;
    }
    if (n == 0) return;
    // bisect, one level per batch over the lanes still open.
    const double bracket = kBracket * mVoxelSize, residual = kResidual * mVoxelSize;
    double t[kMax];
    int open[kMax];
    int openCount = n;
    for (int k = 0; k < n; ++k) open[k] = k;
    while (openCount > 0) {
        Vec3d p[kMax];
        double mid[kMax], sm[kMax];
        int asked[kMax];
        int m = 0;
        for (int j = 0; j < openCount; ++j) {
            const int k = open[j];
            if (!(b[k] - a[k] > bracket)) {
                t[k] = 0.5 * (a[k] + b[k]);
                continue;
            }
            mid[m] = 0.5 * (a[k] + b[k]);
            p[m] = o[k] + d[k] * mid[m];
            asked[m++] = k;
        }
        if (m == 0) break;
        signedValues(p, m, sm);
        openCount = 0;
        for (int j = 0; j < m; ++j) {
            const int k = asked[j];
            if (std::fabs(sm[j]) < residual) {
                t[k] = mid[j];
                continue;
            }
            (sm[j] <= 0 ? b[k] : a[k]) = mid[j];
            open[openCount++] = k;
        }
    }
    // The seven samples of every lane's hit, 7n points in batches of eight, the
    // smooth count at each hit's own point only.
    constexpr int kSamples = 7;
    Vec3d q[kSamples * kMax];
    double sv[kSamples * kMax], smooth[kSamples * kMax];
    Vec3d at[kMax];
    for (int k = 0; k < n; ++k) {
        at[k] = o[k] + d[k] * t[k];
        hitSamples(at[k], 0.5 * mVoxelSize, q + kSamples * k);
    }
    for (int first = 0; first < kSamples * n; first += kMax) {
        unsigned centres = 0;
        for (int j = 0; j < kMax; ++j) centres |= unsigned((first + j) % kSamples == kSamples - 1) << j;
        signedValues(q + first, std::min(kMax, kSamples * n - first), sv + first, smooth + first, centres);
    }
    Vec3f volumeNormal[kMax];
    bool clamped[kMax];
    int clampedLanes[kMax];
    int clampedCount = 0;
    for (int k = 0; k < n; ++k) {
        Hit* hit = &hits[lane[k]];
        volumeNormal[k] = hit->normal;
        finishHitFromSamples(rays[lane[k]], t[k], at[k], sv + kSamples * k, smooth[kSamples * k + 6], hit,
                             &clamped[k]);
        refined[lane[k]] = true;
        if (clamped[k]) clampedLanes[clampedCount++] = k;
    }
    // The escape-mode normals of the clamped lanes (refine's), six points each.
    constexpr int kDifferences = 6;
    Vec3d e[kDifferences * kMax];
    double ev[kDifferences * kMax];
    for (int j = 0; j < clampedCount; ++j) {
        Vec3d s7[kSamples];
        hitSamples(Vec3d(hits[lane[clampedLanes[j]]].position), 0.5 * mVoxelSize, s7);
        std::copy(s7, s7 + kDifferences, e + kDifferences * j);
    }
    for (int first = 0; first < kDifferences * clampedCount; first += kMax)
        escapeValues(e + first, std::min(kMax, kDifferences * clampedCount - first), ev + first);
    for (int j = 0; j < clampedCount; ++j) {
        const int k = clampedLanes[j];
        hits[lane[k]].normal = escapeNormal(ev + kDifferences * j, volumeNormal[k]);
    }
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
