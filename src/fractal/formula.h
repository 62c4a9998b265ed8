#pragma once
/// \file formula.h
/// The iteration formulas, each one definition that every consumer takes from here:
/// the scalar kernel (julia.h), the batched kernel (julia_batch.cpp, every SIMD
/// width GCC clones it for), the direct tracer's SIMD orbits (render/direct.cpp),
/// the culling bound (culling.cpp) and the float/double choice (needsDouble).
///
/// A formula is a small value type with
///  - `step(z, dz, c)`: z ← f(z) + c and the running derivative z' ← f'(z) z'
///    (z'₀ = 1), a template over the number type V of the components (float, double,
///    or a SIMD lane type with +, − and *), so one text serves every kernel;
///  - `degree()`: k with |f(z)| ≈ |z|^k for large |z|. It gives the smooth escape
///    count's log base (μ = n + 1 − log_k(ln|z| / ln R)), the growth bound of |z'|
///    before escape (k R^(k−1) per step: needsDouble) and the lower bound
///    |z_{n+1}| ≥ |z_n|^k − |c| of the direct tracer's bounding sphere;
///  - `penalty(g)`: g^(k−1), the culling bound's factor by which |z'| can grow over
///    a block when |z| can grow by g (culling.cpp, |f'(z)| ∝ |z|^(k−1));
///  - `kSimd`: whether `step` uses only +, − and * (so it runs on SIMD lane types);
///  - `kPolynomial`: whether |f(z)| ≥ |z|^k holds (the bounding sphere, the culling
///    bound and needsDouble rely on it; false for the hypercomplex functions);
///  - `derivativeStart()`: z'₀ (1; √2 in the hypercomplex algebra, hypercomplex.h).
/// The escape test is the same for every formula: |z|² > R² (R the bailout; POV-Ray's
/// hypercomplex test too: x² + y² + z² + w² > exit value).
///
/// Adding a formula: a struct below (or in its own header included here), its
/// enumerator in core/params.h's Formula with its name in scene_params.cpp's
/// formulaNames(), and one case in withFormula(); docs/DESIGN.md walks through z^n.

#include "core/convention.h"
#include "core/params.h"
#include "core/quat.h"

#include <cmath>
#include <type_traits>

#define HAMILTON_FORMULA_INLINE inline __attribute__((always_inline))
/// The same for a lambda (after its parameter list): withFormula's callers pass one
/// per formula, and GCC left the larger ones (z³) out of line, a call per sample.
#define HAMILTON_FORMULA_INLINE_LAMBDA __attribute__((always_inline))

namespace hamilton::fractal {

/// z ← z² + c, z' ← 2 z z' (formula "z2").
struct SquareFormula {
    static constexpr bool kSimd = true;
    static constexpr bool kPolynomial = true;
    static constexpr double derivativeStart() { return 1.0; }
    static constexpr double degree() { return 2.0; }
    template <typename V>
    static HAMILTON_FORMULA_INLINE V penalty(V growth) { return growth; }
    /// z² for z = (w, v) is (w² − |v|², 2 w v): the cross terms of the Hamilton
    /// product cancel exactly (v × v = 0), so they are not computed.
    template <typename V>
    static HAMILTON_FORMULA_INLINE Quat<V> square(const Quat<V>& z)
    {
        const V w2 = z.w + z.w;
        return {z.w * z.w - z.x * z.x - z.y * z.y - z.z * z.z, w2 * z.x, w2 * z.y, w2 * z.z};
    }
    template <typename V>
    HAMILTON_FORMULA_INLINE void step(Quat<V>& z, Quat<V>& dz, const Quat<V>& c) const
    {
        dz = (z + z) * dz;
        z = square(z) + c;
    }
};

/// z ← z³ + c, z' ← z² z' + z z' z + z' z² (formula "z3"; quaternions do not
/// commute, so the derivative of z³ in the direction z' has three terms).
struct CubeFormula {
    static constexpr bool kSimd = true;
    static constexpr bool kPolynomial = true;
    static constexpr double derivativeStart() { return 1.0; }
    static constexpr double degree() { return 3.0; }
    template <typename V>
    static HAMILTON_FORMULA_INLINE V penalty(V growth) { return growth * growth; }
    template <typename V>
    HAMILTON_FORMULA_INLINE void step(Quat<V>& z, Quat<V>& dz, const Quat<V>& c) const
    {
        // One statement per term: the operands of + are unsequenced, and the order
        // of the products decides which of them GCC contracts into FMAs.
        const Quat<V> z2 = SquareFormula::square(z);
        const Quat<V> left = z2 * dz;
        const Quat<V> middle = z * dz * z;
        const Quat<V> right = dz * z2;
        dz = left + middle + right;
        z = z2 * z + c;
    }
};

/// z ← z^n + c for a real power n ≥ 2 (formula "zn", fractal.power), by the polar
/// form: z = |z| (cos θ + u sin θ) with θ ∈ [0, π] the angle from the real axis and
/// u the unit vector part, z^n = |z|^n (cos nθ + u sin nθ) (u² = −1, so this is the
/// power series of exp(n ln z) restricted to the complex plane of 1 and u). A real
/// z (v = 0) keeps u = 0: z^n = |z|^n cos nθ, the real part of either branch.
/// The derivative is the scalar running derivative of the norm: |z|' ← n |z|^(n−1)
/// |z|', the Mandelbulb's (exact in norm for n = 2, where |2 z z'| = 2 |z| |z'|),
/// held in the real component of dz so that |dz| is what the distance estimate uses.
struct PowerFormula {
    static constexpr bool kSimd = false;
    static constexpr bool kPolynomial = true;
    static constexpr double derivativeStart() { return 1.0; }
    double n = 2.0;
    double degree() const { return n; }
    template <typename V>
    HAMILTON_FORMULA_INLINE V penalty(V growth) const { return std::pow(growth, V(n - 1.0)); }
    template <typename V>
    HAMILTON_FORMULA_INLINE void step(Quat<V>& z, Quat<V>& dz, const Quat<V>& c) const
    {
        const V p = V(n);
        const V v2 = z.x * z.x + z.y * z.y + z.z * z.z;
        const V r = std::sqrt(z.w * z.w + v2), v = std::sqrt(v2);
        const V theta = std::atan2(v, z.w);
        const V rn1 = std::pow(r, p - V(1));
        dz = Quat<V>(p * rn1 * std::sqrt(normSquared(dz)), V(0), V(0), V(0));
        const V rn = rn1 * r;
        const V s = v > V(0) ? rn * std::sin(p * theta) / v : V(0);
        z = Quat<V>(rn * std::cos(p * theta) + c.w, s * z.x + c.x, s * z.y + c.y, s * z.z + c.z);
    }
};

} // namespace hamilton::fractal

#include "fractal/hypercomplex.h"

namespace hamilton::fractal {

namespace detail {
/// fn(form) out of line: the polar formula's pow, atan2, sin and cos, inlined beside
/// z² and z³ in a hot caller (the direct tracer's signedValue), made the classic's
/// direct render 4.0 % slower than before formula.h; out of line, 1.9 % (farm-bench,
/// same run). z³ inline: out of line it cost z³ renders 9 %.
template <typename Fn, typename Form>
[[gnu::noinline]] decltype(auto) callOutOfLine(Fn& fn, const Form& form)
{
    return fn(form);
}

/// The hypercomplex formulas of `f`, out of line so that the quaternion callers
/// (hot, inlined) see one branch and one call.
template <typename Fn>
[[gnu::noinline]] decltype(auto) withHypercomplexFormula(Fn& fn, const FractalParams& f)
{
    switch (f.formula) {
    case Formula::Z2: return fn(HyperSquareFormula{});
    case Formula::Z3: return fn(HyperCubeFormula{});
    default: break;
    }
    return fn(HyperFunctionFormula{f.formula, {f.exponent[0], f.exponent[1]}});
}
} // namespace detail

/// Calls fn with the formula of `f` (one of the structs above) and returns its result.
template <typename Fn>
HAMILTON_FORMULA_INLINE decltype(auto) withFormula(const FractalParams& f, Fn&& fn)
{
    if (f.algebra == Algebra::Hypercomplex) return detail::withHypercomplexFormula(fn, f);
    switch (f.formula) {
    case Formula::Z3: return fn(CubeFormula{});
    case Formula::Zn: return detail::callOutOfLine(fn, PowerFormula{f.power});
    default: break; // Z2; the functions are hypercomplex only (validate.cpp)
    }
    return fn(SquareFormula{});
}

/// The degree k of the formula of `f` (see the file comment).
inline double formulaDegree(const FractalParams& f)
{
    return withFormula(f, [](const auto& form) { return form.degree(); });
}

/// Whether the formula of `f` has polynomial growth (kPolynomial): the bounding
/// sphere, the culling bound and the float kernels hold for it.
inline bool formulaIsPolynomial(const FractalParams& f)
{
    return withFormula(f, [](const auto& form) { return std::decay_t<decltype(form)>::kPolynomial; });
}

/// The escape mode's freeze radius F of `form` (core/convention.h, escapeFreezeRadius:
/// F^k ≤ 10^100 for a polynomial formula of degree k; why, there). The hypercomplex
/// functions keep 10⁶: no F bounds their step (exp of 10³ already overflows), which
/// instead holds an overflowing orbit at a large finite |z| (hypercomplex.h).
template <typename Form>
HAMILTON_FORMULA_INLINE double escapeFreezeRadius(const Form& form)
{
    if constexpr (Form::kPolynomial) return hamilton::escapeFreezeRadius(form.degree());
    else return hamilton::kEscapeFreezeRadius;
}

/// The freeze radius of the formula of `f`.
inline double escapeFreezeRadius(const FractalParams& f)
{
    return withFormula(f, [](const auto& form) { return escapeFreezeRadius(form); });
}

} // namespace hamilton::fractal
