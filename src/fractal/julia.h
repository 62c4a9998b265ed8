#pragma once
/// \file julia.h
/// The scalar reference kernel of the quaternion Julia iteration and the 4D slice.
///
/// Iteration: z₀ = p4, z ← f(z) + c with the running derivative z' ← f'(z) z'
/// (z'₀ = 1; for z²: z' ← 2 z z'), escape when |z| > R (the bailout), at most
/// N = max_iterations steps. The formula f, its derivative and its degree k come
/// from fractal/formula.h; the functions below are written once over it. The
/// distance estimate (Hart, Sandin & Kauffman 1989; Crane 2005, "Ray tracing quaternion Julia sets on the GPU") is
///     d(p) = ½ |z| ln|z| / |z'|
/// evaluated at escape. With c = 0, z_n = p^(2^n) and |z'_n| = 2^n |p|^(2^n − 1), so
/// d = ½ |p| ln|p^(2^n)| / 2^n = ½ r ln r exactly, at every iteration count.
///
/// Smooth escape count: μ = n + 1 − log_k(ln|z_n| / ln R) for a point that escapes at
/// step n, and N + 1 for a point that never escapes. At |z_n| → R⁺ the formula gives
/// n + 1, and a point just inside the next band escapes at n + 1 with |z_{n+1}| ≈ R²,
/// which gives n + 1 too: μ is continuous across bands, and across ∂K_N (escape at
/// step N with |z_N| → R⁺) when the interior value is N + 1, its limit there. (An
/// interior value of N put a jump of 1 at ∂K_N, which is where the distance-mode
/// surface lies over much of a set: the 10.0 / 10.999 salt and pepper of issue 15.)
///
/// Orbit trap (optional): the minimum over the iterates z_1 … z_n (n the last step
/// taken: the escape step, or N) of the orbit's 4D distance to a point t,
/// |z_k − t|, or to the hyperplane through t with unit normal u, |(z_k − t) · u|
/// (the four-component dot product). Units: those of the orbit (quaternion space).

#include "core/convention.h"
#include "core/params.h"
#include "core/quat.h"
#include "fractal/formula.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hamilton::fractal {

/// An orbit trap (see the file comment): a point, or the hyperplane through `point`
/// with unit normal `normal`.
struct OrbitTrap {
    bool isPlane = false;
    Quatd point{0, 0, 0, 0};
    Quatd normal{1, 0, 0, 0}; ///< unit
};

/// The trap distance of one iterate.
inline double trapDistance(const OrbitTrap& t, const Quatd& z)
{
    const Quatd d = z - t.point;
    if (t.isPlane) return std::fabs(d.w * t.normal.w + d.x * t.normal.x + d.y * t.normal.y + d.z * t.normal.z);
    return std::sqrt(normSquared(d));
}

/// The outcome of iterating one point.
struct JuliaSample {
    int iterations = 0;       ///< steps taken (== max when it never escaped)
    bool escaped = false;
    double smoothIterations = 0; ///< continuous escape count (max + 1 when it never escaped)
    double zNorm = 0;         ///< |z| at escape (or after the last step)
    double dzNorm = 0;        ///< |z'| at escape (or after the last step)
    /// ½ |z| ln|z| / |z'| when escaped (world units); −1 ("inside") otherwise.
    double distance = -1;
    /// min over the iterates of the trap distance (+∞ when no trap was asked for).
    double orbitTrap = std::numeric_limits<double>::infinity();
};

/// Maps a volume point (x, y, z) to the 4D point x + y i + z j + w k, rotated in
/// 4D by (l, r): p4 ↦ l · p4 · r. With l = r = 1 this is POV-Ray's default slice.
template <typename T>
inline Quat<T> slicePoint(const Vec3<T>& p, T w, const Quat<T>& l, const Quat<T>& r)
{
    return l * Quat<T>(p.x, p.y, p.z, w) * r;
}

/// True when the slice rotation is the identity (the fast path).
inline bool isIdentitySlice(const FractalParams& f)
{
    return f.sliceLeft == Quatd(1, 0, 0, 0) && f.sliceRight == Quatd(1, 0, 0, 0);
}

/// The 4D point of a volume point under the scene's slice.
inline Quatd slicePoint(const FractalParams& f, const Vec3d& p)
{
    return slicePoint(p, f.slice, f.sliceLeft, f.sliceRight);
}

/// iterate() for a given formula (formula.h).
template <typename Form>
HAMILTON_FORMULA_INLINE JuliaSample iterateWith(const Form& form, const Quatd& z0, const FractalParams& f,
                                                const OrbitTrap* trap)
{
    Quatd z = z0;
    Quatd dz(form.derivativeStart(), 0, 0, 0);
    const EscapeLimits limits = escapeLimits(f);
    const double bailout2 = limits.bailout * limits.bailout;
    JuliaSample s;
    int n = 0;
    for (; n < limits.iterations; ++n) {
        form.step(z, dz, f.c);
        if (trap) s.orbitTrap = std::min(s.orbitTrap, trapDistance(*trap, z));
        if (normSquared(z) > bailout2) {
            s.escaped = true;
            ++n;
            break;
        }
    }
    s.iterations = n;
    s.zNorm = std::sqrt(normSquared(z));
    s.dzNorm = std::sqrt(normSquared(dz));
    if (s.escaped) {
        // Smooth escape count: n + 1 − log_k(ln|z| / ln R), continuous across bands.
        s.smoothIterations =
            double(n) + 1.0 - std::log(std::log(s.zNorm) / std::log(limits.bailout)) / std::log(form.degree());
        s.distance = s.dzNorm > 0 ? 0.5 * s.zNorm * std::log(s.zNorm) / s.dzNorm
                                  : std::numeric_limits<double>::infinity();
    } else {
        s.smoothIterations = double(limits.iterations) + 1.0; // the limit at ∂K_N (file comment)
        s.distance = -1.0;
    }
    return s;
}

/// Iterates z ← f(z) + c from z0 with the derivative, as documented above (f the
/// scene's formula). With `trap`, also the orbit trap (the other results are the
/// same either way).
HAMILTON_FORMULA_INLINE JuliaSample iterate(const Quatd& z0, const FractalParams& f, const OrbitTrap* trap = nullptr)
{
    return withFormula(f, [&](const auto& form) HAMILTON_FORMULA_INLINE_LAMBDA { return iterateWith(form, z0, f, trap); });
}

/// The linearised distance to the boundary of K_N = {p : |z_k| ≤ R, k ≤ N}:
/// with f(p) = ln|z_N| − ln R (zero on ∂K_N) and |∇f| ≈ |z'_N| / |z_N|, one Newton
/// step gives f / |∇f| = |z_N| ln(|z_N| / R) / |z'_N| (world units). For a point
/// that never escaped it is ≤ 0; it is the interior half of the level set in the
/// distance mode. Degenerate orbits (|z_N| = 0 or |z'_N| = 0) give −∞ (deep inside).
inline double interiorDistance(const JuliaSample& s, double bailout)
{
    const double e = s.zNorm * (std::log(s.zNorm) - std::log(bailout)) / s.dzNorm;
    return std::isnan(e) ? -std::numeric_limits<double>::infinity() : e;
}

/// The signed value the volume stores before subtracting ε and clamping: the
/// distance estimate for escaping points, the interior distance otherwise.
inline double signedDistance(const JuliaSample& s, double bailout)
{
    return s.escaped ? s.distance : std::min(interiorDistance(s, bailout), 0.0);
}

/// The escape mode (`fractal.surface = "escape"`): the signed linearised distance
/// to the boundary of K_N = {p : |z_k| ≤ R for k = 1..N}. Every point is iterated
/// exactly N steps (no early exit at R); an orbit past the formula's freeze radius F
/// (escapeFreezeRadius, formula.h: 10⁶ for z², z³; why, core/convention.h) is frozen
/// there as far outside. With f(p) = ln|z_N| − ln R, which
/// is ≤ 0 exactly on K_N, and |∇f| ≈ |z'_N| / |z_N|, one Newton step gives
///     s(p) = f / |∇f| = |z_N| ln(|z_N| / R) / |z'_N|,
/// negative exactly on K_N and a first-order distance near ∂K_N, so the zero
/// crossing of the sampled grid is sub-voxel accurate. For c = 0:
/// s = r (ln r − ln R / 2^N), zero at r = R^(1/2^N) (4^(1/1024) ≈ 1.001355).
/// In the returned sample, `distance` is s, `escaped`/`iterations` refer to the
/// first step with |z| > R, and the smooth count is taken at that step.
template <typename Form>
HAMILTON_FORMULA_INLINE JuliaSample iterateEscapeWith(const Form& form, const Quatd& z0, const FractalParams& f,
                                     const OrbitTrap* trap)
{
    const double freeze = escapeFreezeRadius(form);
    Quatd z = z0;
    Quatd dz(form.derivativeStart(), 0, 0, 0);
    const EscapeLimits limits = escapeLimits(f);
    const double bailout2 = limits.bailout * limits.bailout;
    JuliaSample s;
    double escapeNorm2 = 0, escapeDz2 = 0;
    for (int n = 1; n <= limits.iterations; ++n) {
        form.step(z, dz, f.c);
        if (trap) s.orbitTrap = std::min(s.orbitTrap, trapDistance(*trap, z));
        const double r2 = normSquared(z);
        if (!s.escaped && r2 > bailout2) {
            s.escaped = true;
            s.iterations = n;
            escapeNorm2 = r2;
            if constexpr (!Form::kPolynomial) escapeDz2 = normSquared(dz);
        }
        if (r2 > freeze * freeze) break;
    }
    s.zNorm = std::sqrt(normSquared(z));
    s.dzNorm = std::sqrt(normSquared(dz));
    const double e = s.zNorm * (std::log(s.zNorm) - std::log(limits.bailout)) / s.dzNorm;
    s.distance = std::isnan(e) ? -std::numeric_limits<double>::infinity() : e;
    if constexpr (!Form::kPolynomial) {
        // Without polynomial growth an orbit can pass R and come back (1/z of a small
        // component: |z₁| > R, then z₂ ≈ c): it left K_N at that step, so it is outside
        // however it ends, and its value is the one at that step, positive (a vanishing
        // one where that is not finite). A polynomial orbit past R (at or above its escape
        // radius) never comes back: its value is unchanged.
        if (s.escaped && !(s.distance > 0)) {
            const double r = std::sqrt(escapeNorm2);
            const double e1 = r * (std::log(r) - std::log(limits.bailout)) / std::sqrt(escapeDz2);
            s.distance = e1 > 0 ? e1 : std::numeric_limits<double>::min();
        }
    }
    if (s.escaped) {
        s.smoothIterations = double(s.iterations) + 1.0 -
                             std::log(std::log(std::sqrt(escapeNorm2)) / std::log(limits.bailout)) / std::log(form.degree());
    } else {
        s.iterations = limits.iterations;
        s.smoothIterations = double(limits.iterations) + 1.0;
    }
    return s;
}

/// iterateEscapeWith for the scene's formula.
inline JuliaSample iterateEscape(const Quatd& z0, const FractalParams& f, const OrbitTrap* trap = nullptr)
{
    return withFormula(f, [&](const auto& form) HAMILTON_FORMULA_INLINE_LAMBDA { return iterateEscapeWith(form, z0, f, trap); });
}

/// The escape-mode value s(p) of a volume point (world units); see iterateEscape.
inline double escapeDistance(const FractalParams& f, const Vec3d& p)
{
    return iterateEscape(slicePoint(f, p), f).distance;
}

/// The Julia sample of a volume point (world units) under the scene's slice.
HAMILTON_FORMULA_INLINE JuliaSample sample(const FractalParams& f, const Vec3d& p, const OrbitTrap* trap = nullptr)
{
    return iterate(slicePoint(f, p), f, trap);
}

} // namespace hamilton::fractal
