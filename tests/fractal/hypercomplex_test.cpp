// POV-Ray's hypercomplex algebra (fractal/hypercomplex.h, issue 26): the algebra's
// multiplication table and identities, each function against <complex> on each
// idempotent component (split written out here, independently of the header), each
// step's derivative against central differences of the step, the distance estimate
// against finite differences of the potential, the batched kernel against the
// scalar one, and a volume of hypercomplex z² + c with a complex c against two
// independent complex iterations (the set is a product of two complex Julia sets).

#include "fractal/formula.h"
#include "fractal/julia.h"
#include "fractal/julia_batch.h"
#include "fractal/volume.h"
#include "kernel_testing.h"
#include "volume_testing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>
#include <string>
#include <vector>

using namespace hamilton;
using namespace hamilton::fractal;
using C = std::complex<double>;

namespace {

constexpr double kEps = 2.220446049250313e-16;

/// The duplex form as POV-Ray's HFunc writes it, with its variable names: (x, y, z, w)
/// = (1, i, j, k) components, a = (x − w) + i (y + z), b = (x + w) + i (y − z).
void duplex(const Quatd& h, C& a, C& b)
{
    const double x = h.w, y = h.x, z = h.y, w = h.z;
    a = C(x - w, y + z);
    b = C(x + w, y - z);
}

/// Each component function, from <complex> where POV-Ray's definition is the
/// principal branch, else POV-Ray's logarithm formula (acos, acosh, atan, atanh; the
/// test InverseFunctionsInvertTheirForwardFunction checks those independently).
C reference(Formula fn, const C& a, const C& e)
{
    const C i(0, 1), one(1, 0);
    switch (fn) {
    case Formula::Z2: return a * a;
    case Formula::Z3: return a * a * a;
    case Formula::Exp: return std::exp(a);
    case Formula::Reciprocal: return one / a;
    case Formula::Sin: return std::sin(a);
    case Formula::Asin: return std::asin(a);
    case Formula::Sinh: return std::sinh(a);
    case Formula::Asinh: return std::asinh(a);
    case Formula::Cos: return std::cos(a);
    case Formula::Acos: return -i * std::log(a + std::sqrt(a * a - one));
    case Formula::Cosh: return std::cosh(a);
    case Formula::Acosh: return std::log(a + std::sqrt(a * a - one));
    case Formula::Tan: return std::tan(a);
    case Formula::Atan: return 0.5 * i * std::log((one - i * a) / (one + i * a));
    case Formula::Tanh: return std::tanh(a);
    case Formula::Atanh: return 0.5 * std::log((one + a) / (one - a));
    case Formula::Ln: return std::log(a);
    case Formula::Pwr: return std::pow(a, e);
    case Formula::Zn: break;
    }
    return {};
}

const std::vector<Formula>& allFunctions()
{
    static const std::vector<Formula> v{Formula::Z2,    Formula::Z3,   Formula::Exp,   Formula::Reciprocal,
                                        Formula::Sin,   Formula::Asin, Formula::Sinh,  Formula::Asinh,
                                        Formula::Cos,   Formula::Acos, Formula::Cosh,  Formula::Acosh,
                                        Formula::Tan,   Formula::Atan, Formula::Tanh,  Formula::Atanh,
                                        Formula::Ln,    Formula::Pwr};
    return v;
}

FractalParams hyper(Formula fn)
{
    FractalParams f;
    f.algebra = Algebra::Hypercomplex;
    f.formula = fn;
    f.exponent[0] = 2.5;
    f.exponent[1] = 0.7;
    return f;
}

/// One step of the formula of `f` from (z, dz).
void stepOf(const FractalParams& f, Quatd& z, Quatd& dz, const Quatd& c)
{
    withFormula(f, [&](const auto& form) { form.step(z, dz, c); });
}

/// A grid of 5⁴ hypercomplex points, a different set of values per coordinate so that
/// no duplex component is real or imaginary (x ≠ ±y, w ≠ ±z): off every function's
/// branch cuts (the real or imaginary axis beyond ±1, the negative real axis) and
/// its poles.
std::vector<Quatd> grid()
{
    const double w[] = {-0.83, -0.31, 0.17, 0.64, 1.09}, x[] = {-0.77, -0.26, 0.12, 0.58, 0.95},
                 y[] = {-0.69, -0.21, 0.08, 0.47, 1.03}, z[] = {-0.91, -0.43, 0.23, 0.71, 0.99};
    std::vector<Quatd> g;
    for (double a : w)
        for (double b : x)
            for (double c : y)
                for (double d : z) g.emplace_back(a, b, c, d);
    return g;
}

Quatd basis(int n) { return Quatd(n == 0, n == 1, n == 2, n == 3); }

} // namespace

TEST(Hypercomplex, MultiplicationTableIsPovRays)
{
    // 1, i, j, k: i² = j² = −1, k² = +1, ij = ji = k, jk = kj = −i, ik = ki = −j.
    const Quatd one = basis(0), i = basis(1), j = basis(2), k = basis(3);
    EXPECT_EQ(hcx::mul(i, i), -one);
    EXPECT_EQ(hcx::mul(j, j), -one);
    EXPECT_EQ(hcx::mul(k, k), one);
    EXPECT_EQ(hcx::mul(i, j), k);
    EXPECT_EQ(hcx::mul(j, i), k);
    EXPECT_EQ(hcx::mul(j, k), -i);
    EXPECT_EQ(hcx::mul(k, j), -i);
    EXPECT_EQ(hcx::mul(i, k), -j);
    EXPECT_EQ(hcx::mul(k, i), -j);
    for (int n = 0; n < 4; ++n) EXPECT_EQ(hcx::mul(one, basis(n)), basis(n));
}

TEST(Hypercomplex, ProductIsCommutativeAssociativeAndPerComponent)
{
    // Products of numbers in [−1.5, 1.5]⁴: each component a few roundings of terms of
    // size ≤ |p||q| (≤ 9), so 16 ε · 27 bounds a triple product's error generously.
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<double> u(-1.5, 1.5);
    const auto rnd = [&] { return Quatd(u(rng), u(rng), u(rng), u(rng)); };
    const double tol = 16 * kEps * 27;
    for (int t = 0; t < 2000; ++t) {
        const Quatd p = rnd(), q = rnd(), r = rnd();
        EXPECT_LE(norm(hcx::mul(p, q) - hcx::mul(q, p)), tol);
        EXPECT_LE(norm(hcx::mul(hcx::mul(p, q), r) - hcx::mul(p, hcx::mul(q, r))), tol);
        EXPECT_LE(norm(hcx::sqr(p) - hcx::mul(p, p)), tol);
        // The duplex components multiply: (pq)_a = p_a q_a, (pq)_b = p_b q_b.
        C pa, pb, qa, qb, ra, rb;
        duplex(p, pa, pb);
        duplex(q, qa, qb);
        duplex(hcx::mul(p, q), ra, rb);
        EXPECT_LE(std::abs(ra - pa * qa), tol);
        EXPECT_LE(std::abs(rb - pb * qb), tol);
        // |h|² = ½ (|a|² + |b|²)
        EXPECT_NEAR(normSquared(p), 0.5 * (std::norm(pa) + std::norm(pb)), 16 * kEps * 9);
    }
    // The formulas' sqr and cube are z·z and z·z·z.
    const Quatd c(0.1, -0.2, 0.3, -0.4);
    for (int t = 0; t < 500; ++t) {
        const Quatd z0 = rnd();
        Quatd z = z0, dz(1, 0, 0, 0);
        HyperSquareFormula{}.step(z, dz, c);
        EXPECT_LE(norm(z - (hcx::mul(z0, z0) + c)), tol);
        z = z0;
        HyperCubeFormula{}.step(z, dz, c);
        EXPECT_LE(norm(z - (hcx::mul(hcx::mul(z0, z0), z0) + c)), tol);
    }
}

TEST(Hypercomplex, EachFunctionIsTheComplexFunctionOnEachComponent)
{
    // z ← f(z) (c = 0) on 625 grid points, split independently (POV-Ray's HFunc
    // formula), each component against <complex>. Error budget, in ulps: the split
    // of z costs ε |a| in the argument, which f turns into ε |a| |f'(a)|; f itself a
    // few ulps of |f(a)| (glibc's complex functions: ≤ 4 ulps per part); the merge
    // and our re-split 2 ε max(|f(a)|, |f(b)|). 16 ε (|a||f'(a)| + max |f|) leaves a
    // factor of about 2 over the sum.
    const C e(2.5, 0.7);
    for (Formula fn : allFunctions()) {
        const FractalParams f = hyper(fn);
        for (const Quatd& h : grid()) {
            C a, b;
            duplex(h, a, b);
            Quatd z = h, dz(1, 0, 0, 0);
            stepOf(f, z, dz, Quatd(0, 0, 0, 0));
            C za, zb;
            duplex(z, za, zb);
            const C ra = reference(fn, a, e), rb = reference(fn, b, e);
            C da, db;
            hcx::apply(fn, a, e, da);
            hcx::apply(fn, b, e, db);
            const double scale = std::max(std::abs(ra), std::abs(rb));
            const double tolA = 16 * kEps * (std::abs(a) * std::abs(da) + scale);
            const double tolB = 16 * kEps * (std::abs(b) * std::abs(db) + scale);
            EXPECT_LE(std::abs(za - ra), tolA) << "fn " << int(fn) << " at " << h;
            EXPECT_LE(std::abs(zb - rb), tolB) << "fn " << int(fn) << " at " << h;
        }
    }
}

TEST(Hypercomplex, InverseFunctionsInvertTheirForwardFunction)
{
    // POV-Ray's acos, acosh, atan, atanh (its logarithm formulas, not <complex>'s
    // branches) are still inverses: cos(acos a) = a etc., to the conditioning of the
    // composition (16 ε (1 + |a|)·|f'|·|g'| with the derivatives at most ~10 here).
    const C e(2.5, 0.7);
    const std::pair<Formula, C (*)(const C&)> pairs[] = {
        {Formula::Acos, [](const C& w) { return std::cos(w); }},
        {Formula::Acosh, [](const C& w) { return std::cosh(w); }},
        {Formula::Atan, [](const C& w) { return std::tan(w); }},
        {Formula::Atanh, [](const C& w) { return std::tanh(w); }},
        {Formula::Asin, [](const C& w) { return std::sin(w); }},
        {Formula::Asinh, [](const C& w) { return std::sinh(w); }},
        {Formula::Ln, [](const C& w) { return std::exp(w); }}};
    for (const auto& [fn, forward] : pairs)
        for (const Quatd& h : grid()) {
            C a, b, d;
            duplex(h, a, b);
            const C w = hcx::apply(fn, a, e, d);
            EXPECT_LE(std::abs(forward(w) - a), 1e-12 * (1 + std::abs(a)) * std::max(1.0, std::abs(d)))
                << int(fn) << " at " << a;
        }
}

TEST(Hypercomplex, DerivativeIsCentralDifferencesOfTheStep)
{
    // dz ← f'(z) dz per component, against (step(z + t v) − step(z − t v)) / 2t for a
    // random direction v: the difference's error is t² |f'''| / 6 + ε |f| / t, about
    // 1e-10 at t = 1e-5 for these functions on [−1.1, 1.1]⁴; 1e-6 relative to
    // max(|dz|, 1) is a wide margin that a wrong factor (2 for 3, a sign) still fails.
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const Quatd c(-0.2, 0.3, 0.1, -0.15);
    const double t = 1e-5;
    for (Formula fn : allFunctions()) {
        const FractalParams f = hyper(fn);
        int compared = 0;
        for (const Quatd& h : grid()) {
            const Quatd v(u(rng), u(rng), u(rng), u(rng));
            Quatd z = h, dz = v;
            stepOf(f, z, dz, c);
            Quatd zp = h + v * t, zm = h - v * t, dummy(1, 0, 0, 0);
            stepOf(f, zp, dummy, c);
            stepOf(f, zm, dummy, c);
            const Quatd fd = (zp - zm) * (1.0 / (2 * t));
            if (!std::isfinite(normSquared(fd)) || normSquared(dz) > 1e8) continue;
            EXPECT_LE(norm(fd - dz), 1e-6 * std::max(norm(dz), 1.0)) << "fn " << int(fn) << " at " << h;
            ++compared;
        }
        EXPECT_GT(compared, 500) << int(fn);
    }
}

TEST(Hypercomplex, DistanceEstimateAgainstTheGradientOfThePotential)
{
    // Polynomial formulas: G = ln|h_n| / kⁿ, and the distance estimate at step n is
    // DE = ½ |h_n| ln|h_n| / |h'_n| with h'₀ = √2. Central differences of ln|h_n| in
    // the four directions give |∇G| kⁿ; the hypercomplex bound (hypercomplex.h,
    // DESIGN.md) is DE ≤ ½ G / |∇G| (Cauchy–Schwarz: the √2 start makes it hold), and
    // DE ≥ ½ G / |∇G| / √2 when one component dominates. Points: outside, with the
    // orbit taken to |h_n| > 1e6 (where the potential's O(1/|h|) terms are gone).
    std::mt19937_64 rng(12);
    std::uniform_real_distribution<double> u(-1.4, 1.4);
    const Quatd c(-0.5, 0.4, 0.1, 0.05);
    for (Formula fn : {Formula::Z2, Formula::Z3}) {
        const FractalParams f = hyper(fn);
        const double k = formulaDegree(f);
        int compared = 0;
        double lo = 1e9, hi = 0;
        for (int t = 0; t < 400 && compared < 60; ++t) {
            const Quatd h0(u(rng), u(rng), u(rng), u(rng));
            Quatd z = h0, dz(HyperSquareFormula::derivativeStart(), 0, 0, 0);
            int n = 0;
            while (n < 40 && normSquared(z) < 1e12) stepOf(f, z, dz, c), ++n;
            if (normSquared(z) < 1e12 || n < 3) continue;
            const auto logNorm = [&](const Quatd& q) {
                Quatd y = q, dy(1, 0, 0, 0);
                for (int i = 0; i < n; ++i) stepOf(f, y, dy, c);
                return 0.5 * std::log(normSquared(y));
            };
            const double step = 1e-7;
            double g2 = 0;
            for (int a = 0; a < 4; ++a) {
                const double d = (logNorm(h0 + basis(a) * step) - logNorm(h0 - basis(a) * step)) / (2 * step);
                g2 += d * d;
            }
            const double lnz = 0.5 * std::log(normSquared(z));
            const double de = 0.5 * std::sqrt(normSquared(z)) * lnz / std::sqrt(normSquared(dz));
            const double gradientEstimate = 0.5 * lnz / std::sqrt(g2); // ½ G / |∇G|, kⁿ cancels
            const double ratio = de / gradientEstimate;
            lo = std::min(lo, ratio);
            hi = std::max(hi, ratio);
            EXPECT_LE(ratio, 1.0 + 1e-4) << "fn " << int(fn) << " at " << h0;
            EXPECT_GE(ratio, 1.0 / std::sqrt(2.0) - 1e-3) << "fn " << int(fn) << " at " << h0;
            ++compared;
        }
        EXPECT_GE(compared, 30) << int(fn) << " (k = " << k << ")";
    }
}

TEST(Hypercomplex, FunctionsLinearisedDistanceUsesAnUpperBoundOfTheGradient)
{
    // Without polynomial growth there is no Green's function; what the kernels use is
    // the linearised distance |z| ln(|z|/R) / |z'| to the level set |z_n| = R, which
    // needs |z'| / |z| ≥ |∇ ln|z_n|| (with z'₀ = √2: the operator norm bound). Checked
    // by central differences after three steps on the grid.
    const Quatd c(0.3, 0.1, -0.2, 0.05);
    for (Formula fn : allFunctions()) {
        const FractalParams f = hyper(fn);
        int compared = 0;
        for (const Quatd& h0 : grid()) {
            const auto run = [&](const Quatd& q, Quatd& dz) {
                Quatd y = q;
                dz = Quatd(HyperFunctionFormula::derivativeStart(), 0, 0, 0);
                for (int i = 0; i < 3; ++i) stepOf(f, y, dz, c);
                return y;
            };
            Quatd dz;
            const Quatd z = run(h0, dz);
            if (!(normSquared(z) < 1e6) || !(normSquared(z) > 1e-6) || !(normSquared(dz) < 1e10)) continue;
            const double step = 1e-7;
            double g2 = 0;
            for (int a = 0; a < 4; ++a) {
                Quatd d1, d2;
                const double lp = 0.5 * std::log(normSquared(run(h0 + basis(a) * step, d1)));
                const double lm = 0.5 * std::log(normSquared(run(h0 - basis(a) * step, d2)));
                g2 += std::pow((lp - lm) / (2 * step), 2);
            }
            EXPECT_LE(std::sqrt(g2), std::sqrt(normSquared(dz) / normSquared(z)) * (1 + 1e-4) + 1e-6)
                << "fn " << int(fn) << " at " << h0;
            ++compared;
        }
        EXPECT_GT(compared, 50) << int(fn);
    }
}

TEST(Hypercomplex, BatchedKernelMatchesTheScalarKernel)
{
    for (Formula fn : {Formula::Z2, Formula::Z3, Formula::Sin, Formula::Pwr}) {
        FractalParams f = hyper(fn);
        f.c = Quatd(-0.4, 0.3, 0.2, 0.1);
        EXPECT_GT(fractal::testing::expectBatchedDoubleMatchesScalar(f, 20, "formula " + std::to_string(int(fn))), 1000);
    }
}

TEST(Hypercomplex, EscapeModeReadsAnOrbitThatPassedROutsideWhereverItEnds)
{
    // K_N = {p : |z_k| ≤ R for every k ≤ N}: an orbit that passed R at some step is
    // outside, even where a function brings it back (1/z of a small component:
    // |z₁| > R, then z₂ ≈ c). So in escape mode s > 0 exactly where the orbit escaped,
    // in the scalar and the batched kernels alike.
    std::mt19937_64 rng(30);
    std::uniform_real_distribution<double> u(-1.5, 1.5);
    for (Formula fn : allFunctions()) {
        if (fn == Formula::Z2 || fn == Formula::Z3) continue;
        FractalParams f = hyper(fn);
        f.surface = SurfaceMode::Escape;
        f.c = Quatd(-0.2, 0.3, 0.1, 0.05);
        const KernelParams<double> k = KernelParams<double>::make(f);
        BatchPoints<double> in;
        BatchResult<double> out;
        int escaped = 0, wrong = 0, compared = 0;
        for (int b = 0; b < 40; ++b) {
            for (int l = 0; l < kBatchSize; ++l) {
                // A quarter near the origin, where reciprocal's orbits leave and come back.
                const double scale = l % 4 == 0 ? 0.02 : 1.0;
                in.x[l] = scale * u(rng), in.y[l] = scale * u(rng), in.z[l] = scale * u(rng);
            }
            evaluateBatch(k, in, out);
            for (int l = 0; l < kBatchSize; ++l) {
                const JuliaSample s = iterateEscape(slicePoint(f, Vec3d(in.x[l], in.y[l], in.z[l])), f);
                escaped += s.escaped;
                wrong += s.escaped != (s.distance > 0);
                if (std::isfinite(s.distance) && int(out.escapeStep[l]) == (s.escaped ? s.iterations : 0)) {
                    // kernel_testing.h's tolerance: the batch's complex functions are
                    // the same calls, its sums not always in the same order.
                    EXPECT_NEAR(out.distance[l], s.distance, 1e-9 * std::max(std::fabs(s.distance), 1e-3)) << int(fn);
                    EXPECT_EQ(out.distance[l] > 0, s.distance > 0) << int(fn);
                    ++compared;
                }
            }
        }
        EXPECT_EQ(wrong, 0) << "formula " << int(fn) << ": " << wrong << " of " << escaped << " escaped orbits read inside";
        EXPECT_GT(compared, 1000) << int(fn);
    }
    // The analytic case: 1/z + c from |z₀| = 0.01 (both components 0.01 or less).
    FractalParams f = hyper(Formula::Reciprocal);
    f.surface = SurfaceMode::Escape;
    f.c = Quatd(-0.2, 0.3, 0.1, 0.05);
    const JuliaSample s = iterateEscape(slicePoint(f, Vec3d(0.01, 0, 0)), f);
    EXPECT_TRUE(s.escaped);
    EXPECT_EQ(s.iterations, 1);
    EXPECT_GT(s.distance, 0);
}

TEST(Hypercomplex, FunctionsAreNotCulledAndRunInDouble)
{
    // No growth bound for exp … pwr: the float kernels and the culling are off.
    EXPECT_TRUE(formulaIsPolynomial(hyper(Formula::Z2)));
    EXPECT_TRUE(formulaIsPolynomial(hyper(Formula::Z3)));
    for (Formula fn : allFunctions()) {
        if (fn == Formula::Z2 || fn == Formula::Z3) continue;
        EXPECT_FALSE(formulaIsPolynomial(hyper(fn))) << int(fn);
        EXPECT_TRUE(needsDouble(hyper(fn))) << int(fn);
    }
    // The quaternion z² of the same c takes the float kernel (the switch is the formula's).
    EXPECT_FALSE(needsDouble(FractalParams{}));
}

TEST(Hypercomplex, SquareVolumeOfAComplexCIsAProductOfComplexJuliaSets)
{
    // c = −0.12 + 0.75 i (Douady's rabbit; j = k = 0): both duplex components iterate a ← a² + c with
    // the same complex c, so K = K_c × K_c. Slice k = 0: (x, y, z) ↦ a = x + i(y + z),
    // b = x + i(y − z). Voxel centres at least 3 voxels from the surface (|value| ≥
    // 3 h: the band's edge and the tiles beyond it) must be inside exactly when the independent complex iteration keeps
    // ½(|a_n|² + |b_n|²) ≤ R² for n ≤ N (K_N, POV-Ray's test on the hypercomplex norm),
    // and inside also when both complex orbits stay bounded for 400 steps (in K_c × K_c).
    FractalParams f = hyper(Formula::Z2);
    f.c = Quatd(-0.12, 0.75, 0, 0);
    f.maxIterations = 12;
    const VolumeParams v = hamilton::fractal::testing::cube(96, 1.5);
    const Volume vol = buildVolume(f, v, {});
    auto acc = vol.surface->getConstAccessor();
    const C cc(-0.12, 0.75);
    int checked[2] = {0, 0}, inProduct = 0;
    for (int i = -40; i <= 40; i += 2)
        for (int j = -40; j <= 40; j += 2)
            for (int k = -40; k <= 40; k += 2) {
                const double value = acc.getValue(openvdb::Coord(i, j, k));
                if (!(std::fabs(value) >= 2.999 * vol.voxelSize)) continue;
                const double x = i * vol.voxelSize, y = j * vol.voxelSize, z = k * vol.voxelSize;
                C a(x, y + z), b(x, y - z);
                bool inKN = true;
                for (int n = 0; n < f.maxIterations; ++n) {
                    a = a * a + cc;
                    b = b * b + cc;
                    if (0.5 * (std::norm(a) + std::norm(b)) > f.bailout * f.bailout) {
                        inKN = false;
                        break;
                    }
                }
                EXPECT_EQ(value < 0, inKN) << "at " << x << ", " << y << ", " << z;
                ++checked[inKN];
                C pa(x, y + z), pb(x, y - z);
                bool bounded = true;
                for (int n = 0; n < 400 && bounded; ++n) {
                    pa = pa * pa + cc;
                    pb = pb * pb + cc;
                    bounded = std::norm(pa) < 4 && std::norm(pb) < 4;
                }
                if (bounded) {
                    EXPECT_LT(value, 0) << "in K_c × K_c at " << x << ", " << y << ", " << z;
                    ++inProduct;
                }
            }
    EXPECT_GT(checked[0], 20);
    EXPECT_GT(checked[1], 20);
    EXPECT_GT(inProduct, 10);
}

TEST(Hypercomplex, DistanceEstimateIsALowerBoundOfTheTrueDistance)
{
    // c complex (j = k = 0): K = K_c × K_c in the duplex coordinates, so the true
    // distance from h to K is √(½ (d_a² + d_b²)) with d_a, d_b the distances of a, b
    // to the filled complex Julia set K_c (|h|² = ½(|a|² + |b|²)). K_c sampled on a
    // 1200² lattice of spacing 2.8/1200 (points whose orbit stays under 2 for 300
    // steps; its boundary points only): each d within half a lattice diagonal, 1.7e-3.
    // Points at true distance 0.02 … 0.25 from K (4D, from the scalar kernel's sample
    // of the slice point): the kernel's d ≤ the true distance (+ the lattice error).
    const C cc(-0.12, 0.75);
    const int n = 1200;
    const double lo = -1.4, step = 2.8 / n;
    std::vector<char> in(size_t(n) * n);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            C a(lo + (i + 0.5) * step, lo + (j + 0.5) * step);
            int k = 0;
            while (k < 300 && std::norm(a) < 4) a = a * a + cc, ++k;
            in[size_t(i) * n + j] = k == 300;
        }
    std::vector<C> boundary;
    for (int i = 1; i + 1 < n; ++i)
        for (int j = 1; j + 1 < n; ++j)
            if (in[size_t(i) * n + j] && !(in[size_t(i - 1) * n + j] && in[size_t(i + 1) * n + j] &&
                                           in[size_t(i) * n + j - 1] && in[size_t(i) * n + j + 1]))
                boundary.emplace_back(lo + (i + 0.5) * step, lo + (j + 0.5) * step);
    ASSERT_GT(boundary.size(), 1000u);
    const auto inside = [&](const C& a) {
        const int i = int((a.real() - lo) / step), j = int((a.imag() - lo) / step);
        return i >= 0 && j >= 0 && i < n && j < n && in[size_t(i) * n + j];
    };
    const auto dist = [&](const C& a) {
        if (inside(a)) return 0.0;
        double m = 1e9;
        for (const C& b : boundary) m = std::min(m, std::norm(a - b));
        return std::sqrt(m);
    };
    FractalParams f = hyper(Formula::Z2);
    f.c = Quatd(-0.12, 0.75, 0, 0);
    f.maxIterations = 30;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.2, 1.2);
    int compared = 0;
    double worst = 0, least = 1e9;
    for (int t = 0; t < 4000 && compared < 80; ++t) {
        const Vec3d p(u(rng), u(rng), u(rng));
        C a, b;
        duplex(slicePoint(f, p), a, b);
        const double truth = std::sqrt(0.5 * (std::pow(dist(a), 2) + std::pow(dist(b), 2)));
        if (truth < 0.02 || truth > 0.25) continue;
        const JuliaSample s = sample(f, p);
        if (!s.escaped) continue; // in K_30 but not in the lattice's K_c: too close to tell
        EXPECT_LE(s.distance, truth + 1.7e-3) << "at " << p << ": true distance " << truth;
        worst = std::max(worst, s.distance / truth);
        least = std::min(least, s.distance / truth);
        ++compared;
    }
    EXPECT_GE(compared, 40);
    // Measured (2026-12-23): 0.215 … 0.650 over 80 points. With z'₀ = 1 (√2 times this
    // d) these points would still be bounded (0.92 at most): the √2 is what the gradient
    // argument (DistanceEstimateAgainstTheGradientOfThePotential) needs, not what this
    // set happens to show.
    std::printf("hypercomplex z2 d / true distance over %d points: %.3f … %.3f\n", compared, least, worst);
}
