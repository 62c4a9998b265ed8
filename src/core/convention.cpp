#include "core/convention.h"

#include "util/format.h"

#include <algorithm>
#include <cmath>

namespace hamilton {

namespace {
constexpr double kFractalTolerance = 1e-7; ///< POV-Ray's Fractal_Tolerance (core/shape/fractal.cpp)

/// POV-Ray's R, its bounding sphere's radius and √(Exit_Value − 1e-7) (Compute_BBox).
double povRadius(const FractalParams& f)
{
    // One case per algebra: the hypercomplex algebra's is R = 4 (Exit_Value 16, no tolerance).
    if (f.algebra == Algebra::Hypercomplex) return 4.0;
    return std::min(1.0 + norm(f.c) + kFractalTolerance, 2.0);
}
} // namespace

double povExitValue(const FractalParams& f)
{
    // Quaternions: R² + 1e-7. The hypercomplex algebra: 16.
    const double r = povRadius(f);
    return f.algebra == Algebra::Hypercomplex ? r * r : r * r + kFractalTolerance;
}

EscapeLimits povEscapeLimits(const FractalParams& f)
{
    // POV tests z₀…z_{M−1}; ours z₁…z_N, its z₀ test implied (povStartTestImplied).
    return {f.maxIterations - 1, std::sqrt(povExitValue(f))};
}

bool povStartTestImplied(const FractalParams& f)
{
    // |z₁| ≥ |z₀|² − |c| > R² − |c| ≥ R: every formula has degree ≥ 2 and |f(z)| ≥ |z|².
    // The hypercomplex transcendental functions and reciprocal: false (|f(z)| can be small at large |z|).
    if (f.algebra == Algebra::Hypercomplex && f.formula != Formula::Z2 && f.formula != Formula::Z3) return false;
    const double r = povRadius(f);
    return r * r - r >= norm(f.c);
}

double largestSlicePointNorm(const FractalParams& f, const VolumeParams& v)
{
    double p2 = f.slice * f.slice;
    for (int a = 0; a < 3; ++a) p2 += std::max(v.boundsMin[a] * v.boundsMin[a], v.boundsMax[a] * v.boundsMax[a]);
    return norm(f.sliceLeft) * norm(f.sliceRight) * std::sqrt(p2);
}

std::optional<ConventionProblem> conventionProblem(const FractalParams& f, const VolumeParams* volume)
{
    if (f.convention != Convention::Pov) return std::nullopt;
    if (f.maxIterations < 2)
        return ConventionProblem{"fractal.max_iterations",
                                 "under convention = \"pov\" this is POV-Ray's max_iteration M, at least 2 here "
                                 "(POV-Ray's M = 1 tests z₀ alone: the ball |z| ≤ R), got " +
                                     std::to_string(f.maxIterations)};
    if (f.algebra == Algebra::Hypercomplex && !povStartTestImplied(f)) {
        // The functions: POV-Ray's |z₀|² > 16 never fires inside a box within |p₄| ≤ 4.
        if (!volume) return std::nullopt;
        const double largest = largestSlicePointNorm(f, *volume), r = povRadius(f);
        if (largest <= r) return std::nullopt;
        return ConventionProblem{"volume.bounds",
                                 "convention = \"pov\" with a hypercomplex function needs every point of the box "
                                 "within |p| ≤ " + formatNumber(r, 6) + " (POV-Ray's test of |z₀|, which Hamilton "
                                 "does not make), got a corner at |p| = " + formatNumber(largest, 6) +
                                     " (with the slice); shrink volume.bounds"};
    }
    if (!povStartTestImplied(f))
        return ConventionProblem{"fractal.c",
                                 "convention = \"pov\" needs |c| ≤ 2 for quaternions, got |c| = " +
                                     formatNumber(norm(f.c), 6) +
                                     ": beyond it POV-Ray's test of |z₀| ≤ " + formatNumber(povRadius(f), 6) +
                                     " is not implied by Hamilton's of z₁…z_N, which it does not make"};
    return std::nullopt;
}

} // namespace hamilton
