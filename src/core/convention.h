#pragma once
/// \file convention.h
/// What `fractal.max_iterations` and `fractal.bailout` mean (fractal.convention), as
/// the one function every consumer of the two reads them through: the kernels
/// (fractal/julia.h, julia_batch.cpp), the culling, the direct tracer, the colors.
///
/// Hamilton's convention ("hamilton", the default): a point is inside K_N when
/// |z_k| ≤ R for k = 1..N, N = max_iterations, R = bailout.
///
/// POV-Ray 3.7's julia_fractal ("pov"), from its source (facts, not code):
///  - Every Iterate() of every algebra and function (core/math/quaternion.cpp:
///    JuliaFractalRules, Z3FractalRules; core/math/hypercomplex.cpp: Hypercomplex*,
///    ...ReciprocalFractalRules, ...FunctionFractalRules) loops i = 1..Num_Iterations
///    and tests |z_{i−1}|² > Exit_Value *before* stepping: inside when
///    |z_k|² ≤ Exit_Value for k = 0..M−1 (M = max_iteration); z_M is never tested.
///  - Exit_Value is per algebra, the same for every function (core/shape/fractal.cpp,
///    Fractal::Compute_BBox, Fractal_Tolerance = 1e-7): quaternion
///    R = min(1 + |c| + 1e-7, 2), Exit_Value = R² + 1e-7; hypercomplex R = 4,
///    Exit_Value = 16. R is also the radius of its bounding sphere.
///  - max_iteration is floor()ed, and at most 0 becomes 1 (Parser::Parse_Julia_Fractal);
///    its default is 20 (Fractal::Fractal).
///  - `precision` P sets only the ray march's smallest step, 1 / max(P, 1) world units
///    (Fractal::All_Intersections): where the surface is found, not which set it is.
///    It has no counterpart here (the direct mode bisects to 1/100 voxel).
/// So under "pov": N = M − 1 and R = √Exit_Value. POV's test of z₀ is implied by ours
/// of z₁ when R² − R ≥ |c| (|z₁| ≥ |z₀|² − |c| > R² − |c| ≥ R for every formula of
/// degree ≥ 2, the hypercomplex sqr too: its |z²| ≥ |z|²), and then an escaped orbit
/// stays escaped, so {|z_{M−1}| ≤ R} (the escape surface) is POV's set exactly. For a
/// quaternion c that is |c| ≤ 2; beyond it (a dust) the scene is refused
/// (povConventionProblem), as is M < 2 (POV's M = 1 is the ball |z₀| ≤ R).
///
/// The hypercomplex algebra (fractal.algebra) has R = 4 (Exit_Value 16); its sqr and
/// cube imply the z₀ test as above (|h²| ≥ |h|²), its transcendental functions and
/// reciprocal do not, and are rendered as POV-Ray's where every point of the volume's
/// box has |p₄| ≤ 4, so that the test never fails there (largestSlicePointNorm).

#include "core/params.h"

#include <cmath>
#include <optional>
#include <string>

namespace hamilton {

/// The iteration count N and escape radius R in Hamilton's meaning (inside when
/// |z_k| ≤ R for k = 1..N), whatever the scene's convention.
struct EscapeLimits {
    int iterations = 10; ///< N
    double bailout = 4.0; ///< R
};

/// POV-Ray's Exit_Value, the bound on |z|² (Fractal::Compute_BBox; see the file comment).
double povExitValue(const FractalParams& f);

/// N and R under the "pov" convention: M − 1 and √Exit_Value.
EscapeLimits povEscapeLimits(const FractalParams& f);

/// N and R for the scene's convention. Inline: the scalar kernels call it per sample.
inline EscapeLimits escapeLimits(const FractalParams& f)
{
    if (f.convention == Convention::Pov) return povEscapeLimits(f);
    return {f.maxIterations, f.bailout};
}

/// The escape mode's freeze radius F for a polynomial formula of degree k
/// (fractal.surface = "escape"; julia.h, iterateEscape): an orbit is iterated on past
/// the bailout R and frozen, as far outside, at the first step with |z| > F. One
/// definition for every consumer: the kernels, the culling bound, the direct tracer,
/// needsDouble (fractal/formula.h, escapeFreezeRadius, picks it per formula).
///
/// Why this F. The step that takes |z| past F starts from |z| ≤ F, so it computes
/// |z|^k ≤ F^k and |z|² ≤ F^(2k) (plus |c| terms), and multiplies |z'| by at most
/// k F^(k−1); the steps between R and F multiply it by ∏ k |z_i|^(k−1) ≤ k^m F^k in
/// all (|z_i| ≤ F^(1/k^j) j steps from the end: the exponents sum to < k). Capping
/// F^k at 10^kEscapeFreezeDecades = 10^100 keeps |z|² ≤ 10^200 and leaves |z'|²,
/// whose growth k^N / (distance) the distance mode has too, 10^108 of the double
/// range (10^308). F = kEscapeFreezeRadius = 10⁶ while 10^(6k) is within the cap
/// (k ≤ 100/6 ≈ 16.7: z², z³ and zn for n ≤ 16, as before); above it F = 10^(100/k)
/// (36.5 for k = 64, the largest fractal.power). Before, every formula froze at 10⁶,
/// and for zn above n ≈ 25 the last step overflowed (∞/∞ in the escape distance: a
/// point outside read inside).
///
/// Large enough: F ≥ R keeps the sign exact (a frozen orbit has passed R, so it is
/// outside K_N and its value |z_m| ln(|z_m| / R) / |z'_m| > 0; fractal.power refuses
/// R > F, validate.cpp). For c = 0 the frozen value at step m is r (ln r − ln R / k^m)
/// against the unfrozen r (ln r − ln R / k^N), and freezing at |z_m| > F means
/// ln r > ln F / k^m, so their ratio is at least 1 − ln R / ln F (0.90 for R = 4 at
/// F = 10⁶, 0.61 at F = 36.5): frozen points are outside by a margin and their value
/// underestimates (as a distance, conservatively). For c ≠ 0, ln|z_{m+1}| = k ln|z_m|
/// + O(|c| / F^k), F^k ≥ 10^12 for every F here. The smooth escape count is taken at
/// the first step past R, not at F, and does not see it.
inline constexpr double kEscapeFreezeRadius = 1e6;
inline constexpr double kEscapeFreezeDecades = 100; ///< log10 of the cap on F^k (above)

/// F for degree k (see above): 10⁶ while 10^(6k) ≤ 10^100, else 10^(100/k).
inline double escapeFreezeRadius(double degree)
{
    if (degree * 6.0 <= kEscapeFreezeDecades) return kEscapeFreezeRadius;
    return std::pow(10.0, kEscapeFreezeDecades / degree);
}

/// `f` restated in Hamilton's convention (maxIterations = N, bailout = R of
/// escapeLimits): the same set, for a consumer that keeps a copy of the parameters.
inline FractalParams inHamiltonConvention(FractalParams f)
{
    const EscapeLimits limits = escapeLimits(f);
    f.convention = Convention::Hamilton;
    f.maxIterations = limits.iterations;
    f.bailout = limits.bailout;
    return f;
}

/// Whether POV-Ray's test of |z₀| is implied by Hamilton's of |z₁| (R² − R ≥ |c|,
/// for the polynomial formulas).
bool povStartTestImplied(const FractalParams& f);

/// The largest |p₄| over the points of `v`'s box under `f`'s slice: |l| |r|
/// √(max |p|² + w²). Where it is at most POV-Ray's R, its test of |z₀| never fails.
double largestSlicePointNorm(const FractalParams& f, const VolumeParams& v);

/// Why `f` cannot be rendered as POV-Ray would under "pov" (max_iterations < 2, or a
/// z₀ test that is implied neither by the formula, povStartTestImplied, nor by the
/// volume's box, largestSlicePointNorm ≤ R: the hypercomplex functions need the
/// latter), as "<key>: message"'s key and message; nullopt when it can, or under
/// "hamilton". Without `volume` only the formula is asked.
struct ConventionProblem {
    std::string key; ///< "fractal.max_iterations", "fractal.c" or "volume.bounds"
    std::string message;
};
std::optional<ConventionProblem> conventionProblem(const FractalParams& f, const VolumeParams* volume = nullptr);

} // namespace hamilton
