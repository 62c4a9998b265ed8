#pragma once
/// \file hypercomplex.h
/// POV-Ray's hypercomplex algebra (fractal.algebra = "hypercomplex") and its formulas.
///
/// A hypercomplex number h = w + x i + y j + z k (held in a Quat: w, x, y, z) has
/// i² = j² = −1, k² = +1, ij = ji = k, jk = kj = −i, ik = ki = −j: commutative and
/// associative (POV-Ray 3.7, core/shape/fractal/hypercomplex.cpp, HMult). The
/// idempotents e± = (1 ± k)/2 split it into two complex numbers ("duplex form"):
///     a = (w − z) + i (x + y),   b = (w + z) + i (x − y),
///     h = ½ (a.re + b.re) + ½ (a.im + b.im) i + ½ (a.im − b.im) j + ½ (b.re − a.re) k,
/// and h ↦ a, h ↦ b are both algebra homomorphisms onto ℂ (k ↦ −1 and k ↦ +1), so
/// products act per component and every function f is defined as the complex f of
/// each component (POV-Ray's HFunc uses exactly this a, b and this inverse). Norms:
/// |h|² = ½ (|a|² + |b|²).
///
/// The Julia set of f(h) + c is therefore the product K_a × K_b of the complex Julia
/// sets of f + c_a and f + c_b (docs/DESIGN.md, "The hypercomplex algebra").
///
/// Derivative: dz holds the hypercomplex derivative, f'(a) da and f'(b) db per
/// component, started at √2 (derivativeStart): with it |dz|² = |A|² + |B|² for the
/// component derivatives A, B, at least the squared operator norm max(|A|, |B|)² of
/// h₀ ↦ h_n, and ½ |z| ln|z| / |dz| stays at or below ½ G / |∇G| (G = ln|h_n| / kⁿ;
/// the plain start 1 would overestimate it by up to √2, DESIGN.md).

#include "core/params.h"
#include "core/quat.h"

#include <cmath>
#include <complex>
#include <limits>

namespace hamilton::fractal {

namespace hcx {

/// The hypercomplex product (POV-Ray's multiplication table; commutative).
template <typename V>
inline Quat<V> mul(const Quat<V>& p, const Quat<V>& q)
{
    return {p.w * q.w - p.x * q.x - p.y * q.y + p.z * q.z, p.x * q.w + p.w * q.x - p.z * q.y - p.y * q.z,
            p.y * q.w - p.z * q.x + p.w * q.y - p.x * q.z, p.z * q.w + p.y * q.x + p.x * q.y + p.w * q.z};
}

/// h² = h · h with the equal terms merged.
template <typename V>
inline Quat<V> sqr(const Quat<V>& h)
{
    const V w2 = h.w + h.w, x2 = h.x + h.x;
    return {h.w * h.w - h.x * h.x - h.y * h.y + h.z * h.z, w2 * h.x - (h.y + h.y) * h.z, w2 * h.y - x2 * h.z,
            w2 * h.z + x2 * h.y};
}

/// The duplex form: h ↦ (a, b) (see the file comment).
template <typename V>
inline void split(const Quat<V>& h, std::complex<V>& a, std::complex<V>& b)
{
    a = std::complex<V>(h.w - h.z, h.x + h.y);
    b = std::complex<V>(h.w + h.z, h.x - h.y);
}

/// The inverse of split.
template <typename V>
inline Quat<V> merge(const std::complex<V>& a, const std::complex<V>& b)
{
    const V h = V(0.5);
    return {h * (a.real() + b.real()), h * (a.imag() + b.imag()), h * (a.imag() - b.imag()),
            h * (b.real() - a.real())};
}

/// POV-Ray's complex function `fn` at a (its definitions; where one differs from the
/// principal branch of <complex>, POV-Ray's is kept: acos, acosh, atan, atanh are
/// POV-Ray's logarithm formulas) and its derivative in `d`. `e`: pwr's exponent.
template <typename V>
inline std::complex<V> apply(Formula fn, const std::complex<V>& a, const std::complex<V>& e, std::complex<V>& d)
{
    using C = std::complex<V>;
    const C one(V(1), V(0)), i(V(0), V(1));
    switch (fn) {
    case Formula::Exp: d = std::exp(a); return d;
    case Formula::Reciprocal: {
        const C r = one / a;
        d = -r * r;
        return r;
    }
    case Formula::Sin: d = std::cos(a); return std::sin(a);
    case Formula::Asin: d = one / std::sqrt(one - a * a); return std::asin(a); // POV: −i ln(i a + √(1 − a²))
    case Formula::Sinh: d = std::cosh(a); return std::sinh(a);
    case Formula::Asinh: d = one / std::sqrt(a * a + one); return std::asinh(a); // POV: ln(a + √(a² + 1))
    case Formula::Cos: d = -std::sin(a); return std::cos(a);
    case Formula::Acos: {
        const C s = std::sqrt(a * a - one);
        d = -i / s;
        return -i * std::log(a + s);
    }
    case Formula::Cosh: d = std::sinh(a); return std::cosh(a);
    case Formula::Acosh: {
        const C s = std::sqrt(a * a - one);
        d = one / s;
        return std::log(a + s);
    }
    case Formula::Tan: {
        const C t = std::tan(a);
        d = one + t * t;
        return t;
    }
    case Formula::Atan: {
        const C ia = i * a;
        d = one / (one + a * a);
        return V(0.5) * i * std::log((one - ia) / (one + ia));
    }
    case Formula::Tanh: {
        const C t = std::tanh(a);
        d = one - t * t;
        return t;
    }
    case Formula::Atanh:
        d = one / (one - a * a);
        return V(0.5) * std::log((one + a) / (one - a));
    case Formula::Ln: d = one / a; return std::log(a);
    case Formula::Pwr: {
        if (a == C(V(0), V(0))) { // POV-Ray: 0^e = 0
            d = C(V(0), V(0));
            return d;
        }
        const C p = std::exp(e * std::log(a));
        d = e * p / a;
        return p;
    }
    case Formula::Z3: d = V(3) * a * a; return a * a * a;
    case Formula::Z2:
    case Formula::Zn: break; // zn is refused for this algebra (validate.cpp)
    }
    d = V(2) * a;
    return a * a;
}

} // namespace hcx

/// z ← z² + c in the hypercomplex algebra (POV-Ray's sqr), z' ← 2 z z'.
struct HyperSquareFormula {
    static constexpr bool kSimd = true;
    static constexpr bool kPolynomial = true; ///< |f(z)| ≥ |z|^k (formula.h): |h²|² = ½(|a|⁴ + |b|⁴) ≥ |h|⁴
    static constexpr double degree() { return 2.0; }
    static constexpr double derivativeStart() { return 1.4142135623730951; } // √2, see the file comment
    template <typename V>
    static HAMILTON_FORMULA_INLINE V penalty(V growth) { return growth; }
    template <typename V>
    HAMILTON_FORMULA_INLINE void step(Quat<V>& z, Quat<V>& dz, const Quat<V>& c) const
    {
        dz = hcx::mul(z + z, dz);
        z = hcx::sqr(z) + c;
    }
};

/// z ← z³ + c in the hypercomplex algebra (POV-Ray's cube), z' ← 3 z² z'. (POV-Ray
/// 3.7's cube iterates z² instead, HypercomplexZ3FractalRules; DESIGN.md.)
struct HyperCubeFormula {
    static constexpr bool kSimd = true;
    static constexpr bool kPolynomial = true; ///< |h³|² = ½(|a|⁶ + |b|⁶) ≥ |h|⁶ (power means)
    static constexpr double degree() { return 3.0; }
    static constexpr double derivativeStart() { return 1.4142135623730951; }
    template <typename V>
    static HAMILTON_FORMULA_INLINE V penalty(V growth) { return growth * growth; }
    template <typename V>
    HAMILTON_FORMULA_INLINE void step(Quat<V>& z, Quat<V>& dz, const Quat<V>& c) const
    {
        const Quat<V> z2 = hcx::sqr(z);
        const Quat<V> z2x3 = z2 + z2 + z2;
        dz = hcx::mul(z2x3, dz);
        z = hcx::mul(z2, z) + c;
    }
};

/// z ← f(z) + c for POV-Ray's hypercomplex functions exp … pwr (fractal.formula), f
/// the complex function per component (hcx::apply), z' ← f'(z) z' per component.
/// No polynomial growth: degree() = 2 is only the smooth count's log base (the
/// colouring), kPolynomial = false keeps it out of the bounding sphere (direct.cpp)
/// and the float/double choice (always double) and out of the culling (no bound is
/// known: every voxel is evaluated, volume.cpp). An orbit whose value overflows (exp,
/// sinh … of a large component, 1/0, ln 0) has escaped; it is held at a large finite
/// |z| = B = (max)^(1/4) with |z'| = B / ε (ε the machine epsilon): a positive,
/// vanishing distance, ½ ε ln B ≈ 2·10⁻¹⁴ (escape mode: ε (ln B − ln R)), outside and
/// no step. |z'|² = B² / ε² stays finite (before, |z'| = B³ squared to ∞, and the
/// distance was 0: in escape mode, where orbits step on to the freeze radius and exp
/// overflows from |z| ≈ 710, such points read as the surface).
struct HyperFunctionFormula {
    static constexpr bool kSimd = false;
    static constexpr bool kPolynomial = false;
    Formula fn = Formula::Exp;
    double exponent[2] = {2.0, 0.0};
    double degree() const { return 2.0; }
    static constexpr double derivativeStart() { return 1.4142135623730951; }
    template <typename V>
    HAMILTON_FORMULA_INLINE V penalty(V growth) const { return growth; } // unused: never culled
    template <typename V>
    void step(Quat<V>& z, Quat<V>& dz, const Quat<V>& c) const
    {
        using C = std::complex<V>;
        const C e{V(exponent[0]), V(exponent[1])};
        C a, b, da, db, fa, fb;
        hcx::split(z, a, b);
        hcx::split(dz, da, db);
        C ga, gb;
        fa = hcx::apply(fn, a, e, ga);
        fb = hcx::apply(fn, b, e, gb);
        const Quat<V> nz = hcx::merge(fa, fb) + c;
        const Quat<V> ndz = hcx::merge(ga * da, gb * db);
        const V n2 = normSquared(nz), d2 = normSquared(ndz);
        if (std::isfinite(n2) && std::isfinite(d2)) {
            z = nz;
            dz = ndz;
            return;
        }
        const V big = std::sqrt(std::sqrt(std::numeric_limits<V>::max()));
        z = Quat<V>(big, V(0), V(0), V(0));
        dz = Quat<V>(big / std::numeric_limits<V>::epsilon(), V(0), V(0), V(0));
    }
};

} // namespace hamilton::fractal
