#pragma once
/// \file direct.h
/// The direct mode's Tracer: sphere tracing of the analytic distance estimate with no
/// volume, the reference that the volume path must match.
///
/// The signed value is the volume's: s(p) = max(d(p), 0) − ε with d = ½|z| ln|z| / |z'|
/// at escape and d = 0 for points that never escape (inside), ε =
/// FractalParams::epsilonFor(voxel size). Rays are clipped to the volume's bounds (the
/// region the volume path samples) and to a bounding sphere about the origin of
/// radius r_N + 8ε + 2 voxels. Beyond r_b, the root of r^k − r − |c| = 0 (k = 2, 3),
/// |z^k + c| ≥ |z|^k − |c| > |z|, so orbits grow; r_N is the smallest radius from which
/// that lower bound, iterated, passes the bailout within max_iterations, so every
/// point beyond r_N escapes in time (4D norm: unit slice rotations keep it, w adds to
/// it). The margin covers the ε-offset, which the estimate d can place up to ~4ε out.
/// Steps are t ← t + max(κ·s, ⅒ voxel) with κ = 0.9 (the estimate is the lower bound
/// of the Hubbard–Douady distance bounds only asymptotically), and a sign change is
/// bisected to 1/100 voxel.
///
/// Escape mode (FractalParams::surface == SurfaceMode::Escape, issue 8): s(p) is the
/// fractal's fractal::escapeDistance, |z_N| ln(|z_N|/R) / |z′_N| after exactly N steps
/// (orbits past the formula's freeze radius F frozen: fractal::escapeFreezeRadius, 10⁶
/// for z², z³), negative exactly on K_N = {p : |z_k| ≤ R, k ≤ N}; no ε.
/// Far from the set s ≈ (1 − ln R / ln|z|) |z| ln|z| / |z′| ≈ 1.8 d at F = 10⁶ (d the
/// estimate above; 1.2 d at zn n = 64's F = 36.5: shorter steps, not longer), and
/// near ∂K_N it is one Newton step on ln|z_N|,
/// which overshoots where ln|z_N| is concave along the ray; so the step is κ_e·s with
/// κ_e = 0.45 (= 0.9/2: the distance mode's step on d where s ≈ 2d, shorter near the
/// boundary), again at least ⅒ voxel, and the first point with s ≤ 0 is bisected on
/// the sign of s to 1/100 voxel. The bounding sphere is r_N + 2 voxels (K_N lies in
/// r_N by the same argument). A feature thinner than ⅒ voxel along the ray can be
/// stepped over, as in the distance mode; the volume cannot hold it either.

#include "core/params.h"
#include "render/ray.h"

namespace hamilton::render {

class DirectTracer final : public Tracer {
public:
    /// volume.voxelSize (world units) sets ε (when the scene leaves it at "half a voxel"),
    /// the tolerances and the normal's difference step.
    /// `maxLanes`: the most orbits refine() iterates per batch: 8 (the default; 8 only
    /// where the CPU has AVX-512F, else 4), 4, or 1 (the scalar kernel, no batches).
    /// Every choice gives bitwise the same values (the tests compare them).
    DirectTracer(const FractalParams& fractal, const VolumeParams& volume, int maxLanes = 8);

    Context* newContext() const override { return new Context; }
    bool intersect(Context&, const Ray&, float tMin, float tMax, Hit* hit) const override;
    bool isOccluded(Context&, const Ray&, float tMin, float tMax) const override;
    bool isInside(Context&, const Vec3f& p) const override;
    float voxelSize() const override { return float(mVoxelSize); }

    /// s(p), world units: max(d, 0) − ε, or the escape-mode value (see above).
    double signedValue(const Vec3d& p) const;

    /// Refines a volume hit with the analytic estimate: looks for the root of s along
    /// the ray within `window` (world units) of hit->t (a sign change of s at the ends,
    /// bisected to 1/100 voxel) and, when found, replaces the hit's distance,
    /// position, normal and iteration count with the analytic ones. Returns false
    /// (and leaves the hit) when s has no sign change there (detail the volume
    /// smoothed away, or added).
    ///
    /// Where one of the normal's six samples (±½ voxel) lies in K_N (distance mode),
    /// s is the constant −ε there, and where the surface is ∂K_N itself (s jumps from
    /// −ε to d − ε > 0 across it, the case over much of the classic set) each
    /// difference only says which of its two samples escaped: the normal snapped to
    /// (±1, ±1, ±1)/√3 or, with both samples of an axis inside, to a diagonal with
    /// that component exactly 0. Those normals, up to a quarter turn off their
    /// neighbours', gave the dotted lines and speckled shadow edges of refined hits
    /// (issue 15). At such hits the normal is the central difference (±½ voxel) of
    /// the escape-mode value |z_N| ln(|z_N|/R) / |z′_N| (fractal::escapeDistance),
    /// whose zero set is ∂K_N and which is continuous across it; the volume's normal
    /// where that gradient vanishes or is not finite.
    bool refine(const Ray& ray, double window, Hit* hit) const;
    /// refine() of the `count` ≤ 8 hits hits[i] along rays[i] where found[i]
    /// (refined[i]: its answer; false where not found), bitwise refine()'s hits: the
    /// rays are bisected in lockstep, one point of each per batch of orbits, which
    /// takes about half of refine()'s batches for a packet of eight hits.
    void refineMany(const Ray* rays, const bool* found, int count, double window, Hit* hits, bool* refined) const;
    double boundingRadius() const { return mRadius; }
    /// signedValue of `count` ≤ 8 points and, with `smooth`, their smooth iteration
    /// counts (fractal::sample's): for z² in the distance mode on an AVX2 CPU in
    /// batches of orbits (eight at once with AVX-512, else four), with the scalar
    /// kernel's operations in its order (no FMA), so bitwise the scalar values;
    /// otherwise one at a time. refine() runs on it.
    void signedValues(const Vec3d* p, int count, double* s, double* smooth = nullptr) const;
    /// fractal::escapeDistance of `count` ≤ 8 points, bitwise: batched where
    /// signedValues is (the orbits frozen only past the freeze radius, as iterateEscape's),
    /// otherwise one at a time.
    void escapeValues(const Vec3d* p, int count, double* e) const;

private:
    bool march(const Ray& ray, double tMin, double tMax, double* tHit) const;
    double bisect(const Vec3d& o, const Vec3d& d, double a, double b) const;
    /// The hit at t; `clamped` (when given): a normal sample lies in K_N, where s is
    /// the constant −ε (distance mode).
    void fillHit(const Ray& ray, double t, Hit* hit, bool* clamped = nullptr) const;
    /// ≤ 8 orbits of the batched kernel, frozen past bailout2.
    void orbits(const Vec3d* p, int count, double bailout2, int* steps, bool* escaped, double* zz,
                double* dd) const;
    /// bisect and fillHit on signedValues: the same results, fewer passes. `sv`: the
    /// values of the first `depth` levels' midpoints below [a, b], in tree order.
    double bisectBatch(const Vec3d& o, const Vec3d& d, double a, double b, int depth, const double* sv) const;
    void fillHitBatch(const Ray& ray, double t, Hit* hit, bool* clamped) const;
    /// signedValues with the smooth counts of the points whose bit is set in `smoothMask` only.
    void signedValues(const Vec3d* p, int count, double* s, double* smooth, unsigned smoothMask) const;
    /// The hit at distance t, point p, from its seven samples' values `sv` (hitSamples'
    /// order) and the smooth count at p; `clamped`: a difference sample lies in K_N.
    void finishHitFromSamples(const Ray& ray, double t, const Vec3d& p, const double* sv, double smooth, Hit* hit,
                              bool* clamped) const;

    FractalParams mFractal; ///< in Hamilton's convention (core/convention.h: inHamiltonConvention)
    double mVoxelSize;
    double mEpsilon;
    double mRadius;
    double mStepFactor; ///< κ or κ_e
    bool mEscape;       ///< SurfaceMode::Escape
    bool mBatch;        ///< refine on the SIMD orbit kernel (a kSimd formula, distance mode, AVX2 CPU)
    int mLanes;         ///< orbits per batch: 8 with AVX-512F, else 4
    double mLogBailout; ///< ln R, as the smooth count's std::log(bailout)
    double mLogDegree;  ///< ln k, as the smooth count's std::log(form.degree())
    Vec3d mBoundsMin, mBoundsMax;
};

} // namespace hamilton::render
