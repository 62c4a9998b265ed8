// The batched Julia kernel (see julia_batch.h). Every loop below runs over the
// kBatchSize lanes with no early exit and no calls, so GCC vectorises it (checked
// with -fopt-info-vec-optimized). The entry points are cloned for AVX-512
// ("arch=x86-64-v4": F, BW, CD, DQ, VL; 16 float lanes per instruction), for AVX2 +
// FMA ("arch=x86-64-v3", 8 lanes; dispatched on CPU features, not on the CPU model
// as "arch=haswell" would be, which AMD CPUs fail) and for the baseline (SSE2); the
// loader picks the clone once (an ifunc), so every call on a machine uses the same
// code and results do not depend on threads. The AVX-512 and AVX2 clones compute
// bitwise the same values: every lane loop is element-wise (no reduction whose
// order would follow the vector width) and both contract the same a·b + c into
// FMA (tests/fractal/kernel_clones_test.sh compares the two on 1.3 million points).

#include "fractal/julia_batch.h"

#include "core/convention.h"
#include "fractal/formula.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

// CMakeLists.txt compiles this file with -fno-math-errno (sqrt never needs errno:
// every argument is a sum of squares) and -fno-trapping-math (we never test
// floating-point flags); otherwise GCC keeps the branches of sqrt's errno path and
// of the selects, sees control flow, and does not vectorise the lane loops.

#ifndef HAMILTON_CLONES  // tests/fractal/kernel_clones_test.sh builds it once per -march instead
#define HAMILTON_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
#define HAMILTON_INLINE inline __attribute__((always_inline))
#define HAMILTON_INLINE_LAMBDA __attribute__((always_inline))

namespace hamilton::fractal {

template <typename T>
KernelParams<T> KernelParams<T>::make(const FractalParams& f)
{
    KernelParams<T> k;
    for (int i = 0; i < 4; ++i) {
        k.c[i] = T(f.c[i]);
        k.left[i] = T(f.sliceLeft[i]);
        k.right[i] = T(f.sliceRight[i]);
    }
    k.slice = T(f.slice);
    k.identitySlice = f.sliceLeft == Quatd(1, 0, 0, 0) && f.sliceRight == Quatd(1, 0, 0, 0);
    k.formula = f.formula;
    k.power = T(f.power);
    k.algebra = f.algebra;
    k.exponent[0] = f.exponent[0];
    k.exponent[1] = f.exponent[1];
    k.derivativeStart = T(withFormula(f, [](const auto& form) { return form.derivativeStart(); }));
    k.escapeMode = f.surface == SurfaceMode::Escape;
    const EscapeLimits limits = escapeLimits(f);
    k.maxIterations = limits.iterations;
    k.bailout = T(limits.bailout);
    k.bailout2 = T(limits.bailout * limits.bailout);
    const double freeze = escapeFreezeRadius(f);
    k.freeze2 = T(freeze * freeze);
    k.logBailout = T(std::log(limits.bailout));
    k.invLogDegree = T(1.0 / std::log(formulaDegree(f)));
    return k;
}

template <typename T>
void KernelParams<T>::setTrap(const OrbitTrap& t)
{
    trap = t.isPlane ? 2 : 1;
    for (int i = 0; i < 4; ++i) {
        trapPoint[i] = T(t.point[i]);
        trapNormal[i] = T(t.normal[i]);
    }
}

template struct KernelParams<float>;
template struct KernelParams<double>;

bool needsDouble(const FractalParams& f)
{
    // The log10 of the largest |z'| the float kernel could reach, against |z'|² ≤
    // FLT_MAX (log10 |z'| < 19.26; 18.5 leaves room for the |c| the bound below leaves
    // out). Step i from an orbit's end multiplies |z'| by at most k |z|^(k−1) (k the
    // degree; times √2 for hypercomplex numbers, whose products are not
    // norm-multiplicative: |h g| ≤ √2 |h| |g|, hypercomplex.h). Before escape |z| ≤ R;
    // in escape mode an orbit steps on past R while |z| ≤ F (the freeze radius), and as
    // |z| at least takes the power k per step (|h²| ≥ |h|² too), step i from the end
    // had |z| ≤ F^(1/k^i). (The bound before counted N steps below R plus 30 decades:
    // the last step alone from F = 1e6 multiplies |z'| by k F^(k−1), 3·10¹² for z³,
    // and the z³ escape volumes from N = 4 on held shells of NaN read as inside;
    // tests/fractal/escape_test.cpp.)
    // No growth bound without polynomial growth (the hypercomplex functions): double.
    if (!formulaIsPolynomial(f)) return true;
    const double k = formulaDegree(f);
    const EscapeLimits limits = escapeLimits(f);
    const bool escape = f.surface == SurfaceMode::Escape;
    const double logR = std::log10(std::max(limits.bailout, 1.0));
    const double logF = std::log10(escapeFreezeRadius(f));
    const double logProduct = std::log10(k) + (f.algebra == Algebra::Hypercomplex ? std::log10(std::sqrt(2.0)) : 0.0);
    // |z| after the last step, up to F^k in escape mode, must square within float too
    // (z², z³ at F = 10⁶: 10^24, 10^36; zn from n ≈ 3.1 on takes double).
    if (escape && 2.0 * k * logF > 37.0) return true;
    double total = 0, logZ = logF;
    for (int i = 0; i < limits.iterations; ++i, logZ /= k)
        total += logProduct + (k - 1) * (escape ? std::max(logR, logZ) : logR);
    return total > 18.5;
}

namespace {

constexpr int B = kBatchSize;

/// Cephes logf on n ≤ B values; see julia_batch.h.
HAMILTON_INLINE void logLanes(const float* x, float* out)
{
    alignas(64) uint32_t bits[B];
    alignas(64) float mant[B];
    alignas(64) float expo[B];
    std::memcpy(bits, x, sizeof(bits));
    for (int l = 0; l < B; ++l) {
        const uint32_t b = bits[l];
        expo[l] = float(int32_t((b >> 23) & 0xffu) - 126);
        bits[l] = (b & 0x007fffffu) | 0x3f000000u; // mantissa in [0.5, 1)
    }
    std::memcpy(mant, bits, sizeof(mant));
    for (int l = 0; l < B; ++l) {
        float m = mant[l];
        float e = expo[l];
        const bool low = m < 0.707106781186547524f;
        e = low ? e - 1.0f : e;
        m = low ? m + m - 1.0f : m - 1.0f;
        const float z = m * m;
        float y = 7.0376836292e-2f;
        y = y * m - 1.1514610310e-1f;
        y = y * m + 1.1676998740e-1f;
        y = y * m - 1.2420140846e-1f;
        y = y * m + 1.4249322787e-1f;
        y = y * m - 1.6668057665e-1f;
        y = y * m + 2.0000714765e-1f;
        y = y * m - 2.4999993993e-1f;
        y = y * m + 3.3333331174e-1f;
        y = y * m * z;
        y += -2.12194440e-4f * e;
        y += -0.5f * z;
        float r = m + y;
        r += 0.693359375f * e;
        const float v = x[l];
        r = v == 0.0f ? -std::numeric_limits<float>::infinity() : r;
        r = v == std::numeric_limits<float>::infinity() ? v : r;
        r = ((v < 0.0f) | (v != v)) ? std::numeric_limits<float>::quiet_NaN() : r;
        out[l] = r;
    }
}

HAMILTON_INLINE void logLanes(const double* x, double* out)
{
    for (int l = 0; l < B; ++l) out[l] = std::log(x[l]);
}

/// The orbit state of a batch of N lanes: z, z', and the bookkeeping of frozen lanes.
template <typename T, int N = B>
struct alignas(64) Lanes {
    T zw[N], zx[N], zy[N], zz[N];
    T dw[N], dx[N], dy[N], dz[N];
    T stop[N];     // step at which the lane froze (0: running)
    T firstEsc[N]; // step at which |z| > R first (escape mode)
    T escR2[N];    // |z|² at that step (escape mode)
    T escD2[N];    // |z'|² at that step (escape mode, formulas without polynomial growth)
    T trap[N];     // min trap distance so far (squared for a point trap)
};

/// One step of every lane, from `a` into `b` (two buffers: GCC if-converts the
/// selects only when the stores do not go back to the arrays just read). The step
/// itself is the formula's (formula.h), on one lane's components.
template <typename T, typename Form, bool Escape, int Trap = 0, int N = B>
HAMILTON_INLINE void stepLanes(const KernelParams<T>& k, const Form& form, const Lanes<T, N>& a, Lanes<T, N>& b,
                               T step)
{
    const Quat<T> c(k.c[0], k.c[1], k.c[2], k.c[3]);
    const T limit2 = Escape ? k.freeze2 : k.bailout2;
    const T bailout2 = k.bailout2;
    for (int l = 0; l < N; ++l) {
        const T w = a.zw[l], x = a.zx[l], y = a.zy[l], z = a.zz[l];
        const T aw = a.dw[l], ax = a.dx[l], ay = a.dy[l], az = a.dz[l];
        Quat<T> zq(w, x, y, z), dq(aw, ax, ay, az);
        form.step(zq, dq, c);
        const T nw = zq.w, nx = zq.x, ny = zq.y, nz = zq.z;
        const T ndw = dq.w, ndx = dq.x, ndy = dq.y, ndz = dq.z;
        const T r2 = nw * nw + nx * nx + ny * ny + nz * nz;
        const T st = a.stop[l];
        const bool live = st == T(0);
        b.zw[l] = live ? nw : w;
        b.zx[l] = live ? nx : x;
        b.zy[l] = live ? ny : y;
        b.zz[l] = live ? nz : z;
        b.dw[l] = live ? ndw : aw;
        b.dx[l] = live ? ndx : ax;
        b.dy[l] = live ? ndy : ay;
        b.dz[l] = live ? ndz : az;
        if constexpr (Escape) {
            const bool first = live & (a.firstEsc[l] == T(0)) & (r2 > bailout2);
            b.firstEsc[l] = first ? step : a.firstEsc[l];
            b.escR2[l] = first ? r2 : a.escR2[l];
            if constexpr (!Form::kPolynomial)
                b.escD2[l] = first ? ndw * ndw + ndx * ndx + ndy * ndy + ndz * ndz : a.escD2[l];
        }
        b.stop[l] = (live & (r2 > limit2)) ? step : st;
    }
    if constexpr (Trap != 0) {
        // The trap distance of the new iterate (squared for a point: one sqrt at the
        // end), in a loop of its own so that the step above compiles to the same
        // instructions with or without a trap (in one loop GCC contracted the orbit's
        // products into FMAs differently). A frozen lane holds its last iterate, whose
        // distance is already in the minimum.
        for (int l = 0; l < N; ++l) {
            const T tw = b.zw[l] - k.trapPoint[0], tx = b.zx[l] - k.trapPoint[1], ty = b.zy[l] - k.trapPoint[2],
                    tz = b.zz[l] - k.trapPoint[3];
            T m;
            if constexpr (Trap == 1) {
                m = tw * tw + tx * tx + ty * ty + tz * tz;
            } else {
                const T p = tw * k.trapNormal[0] + tx * k.trapNormal[1] + ty * k.trapNormal[2] + tz * k.trapNormal[3];
                m = p < T(0) ? -p : p;
            }
            const T old = a.trap[l];
            b.trap[l] = m < old ? m : old;
        }
    }
}

/// True while some lane runs.
template <typename T, int N = B>
HAMILTON_INLINE bool anyRunning(const Lanes<T, N>& a)
{
    int running = 0;
    for (int l = 0; l < N; ++l) running |= int(a.stop[l] == T(0));
    return running != 0;
}

/// The start of N orbits: z₀ the slice point of (x, y, z), z'₀ = 1.
template <typename T, int N>
HAMILTON_INLINE void startLanes(const KernelParams<T>& k, const T* px, const T* py, const T* pz, Lanes<T, N>& s)
{
    // The slice: (x, y, z) ↦ l · (x + y i + z j + w k) · r.
    if (k.identitySlice) {
        for (int l = 0; l < N; ++l) {
            s.zw[l] = px[l];
            s.zx[l] = py[l];
            s.zy[l] = pz[l];
            s.zz[l] = k.slice;
        }
    } else {
        const T lw = k.left[0], lx = k.left[1], ly = k.left[2], lz = k.left[3];
        const T rw = k.right[0], rx = k.right[1], ry = k.right[2], rz = k.right[3];
        for (int l = 0; l < N; ++l) {
            const T pw = px[l], qx0 = py[l], qy0 = pz[l], qz0 = k.slice;
            // q = l · p (Hamilton product, as Quat::operator*)
            const T qw = lw * pw - lx * qx0 - ly * qy0 - lz * qz0;
            const T qx = lw * qx0 + lx * pw + ly * qz0 - lz * qy0;
            const T qy = lw * qy0 - lx * qz0 + ly * pw + lz * qx0;
            const T qz = lw * qz0 + lx * qy0 - ly * qx0 + lz * pw;
            s.zw[l] = qw * rw - qx * rx - qy * ry - qz * rz;
            s.zx[l] = qw * rx + qx * rw + qy * rz - qz * ry;
            s.zy[l] = qw * ry - qx * rz + qy * rw + qz * rx;
            s.zz[l] = qw * rz + qx * ry - qy * rx + qz * rw;
        }
    }
    for (int l = 0; l < N; ++l) {
        s.dw[l] = k.derivativeStart;
        s.dx[l] = s.dy[l] = s.dz[l] = 0;
        s.stop[l] = s.firstEsc[l] = s.escR2[l] = s.escD2[l] = 0;
        s.trap[l] = std::numeric_limits<T>::infinity();
    }
}

/// The iteration of one batch under the formula `form`. Escape: iterate N steps,
/// freezing an orbit only past the formula's escapeFreezeRadius; otherwise freeze at
/// the bailout.
template <typename T, typename Form, bool Escape, int Trap>
HAMILTON_INLINE void run(const KernelParams<T>& k, const Form& form, const BatchPoints<T>& in, BatchResult<T>& out)
{
    Lanes<T> bufA, bufB;
    startLanes(k, in.x, in.y, in.z, bufA);

    // Two steps per round, A → B → A, so the state ends in bufA or bufB.
    const Lanes<T>* last = &bufA;
    for (int n = 1; n <= k.maxIterations; n += 2) {
        stepLanes<T, Form, Escape, Trap>(k, form, bufA, bufB, T(n));
        last = &bufB;
        if (!anyRunning(bufB) || n + 1 > k.maxIterations) break;
        stepLanes<T, Form, Escape, Trap>(k, form, bufB, bufA, T(n + 1));
        last = &bufA;
        if (!anyRunning(bufA)) break;
    }
    const Lanes<T>& f = *last;

    // Distances and the smooth escape count.
    alignas(64) T zn[B], dzn[B], lnz[B], ratio[B], lnRatio[B], esc[B], lnEsc[B];
    for (int l = 0; l < B; ++l) {
        zn[l] = std::sqrt(f.zw[l] * f.zw[l] + f.zx[l] * f.zx[l] + f.zy[l] * f.zy[l] + f.zz[l] * f.zz[l]);
        dzn[l] = std::sqrt(f.dw[l] * f.dw[l] + f.dx[l] * f.dx[l] + f.dy[l] * f.dy[l] + f.dz[l] * f.dz[l]);
        esc[l] = Escape ? std::sqrt(f.escR2[l]) : zn[l];
    }
    logLanes(zn, lnz);
    if (k.smoothCount) {
        if constexpr (Escape) logLanes(esc, lnEsc);
        for (int l = 0; l < B; ++l) {
            const T le = Escape ? lnEsc[l] : lnz[l];
            ratio[l] = le / k.logBailout;
        }
        logLanes(ratio, lnRatio);
    } else {
        for (int l = 0; l < B; ++l) lnRatio[l] = T(0);
    }
    const T inf = std::numeric_limits<T>::infinity();
    const T interiorCount = T(k.maxIterations + 1); // julia.h: the limit of μ at ∂K_N
    for (int l = 0; l < B; ++l) {
        const T fe = Escape ? f.firstEsc[l] : f.stop[l];
        const bool escaped = fe > T(0);
        // e = |z| ln(|z| / R) / |z'|: the linearised distance to ∂K_N.
        T e = zn[l] * (lnz[l] - k.logBailout) / dzn[l];
        e = e != e ? -inf : e;
        if constexpr (Escape && !Form::kPolynomial) {
            // An orbit that passed R and came back (julia.h, iterateEscapeWith): its
            // value at the step it left K_N, positive.
            if (escaped && !(e > T(0))) {
                const T e1 = esc[l] * (std::log(esc[l]) - k.logBailout) / std::sqrt(f.escD2[l]);
                e = e1 > T(0) ? e1 : std::numeric_limits<T>::min();
            }
        }
        T d = e;
        if constexpr (!Escape) {
            T de = T(0.5) * zn[l] * lnz[l] / dzn[l];
            de = dzn[l] > T(0) ? de : inf;
            const T inside = e < T(0) ? e : T(0);
            d = escaped ? de : inside;
        }
        out.distance[l] = d;
        out.escapeStep[l] = fe;
        out.smoothIterations[l] = escaped ? fe + T(1) - lnRatio[l] * k.invLogDegree : interiorCount;
    }
    if constexpr (Trap == 1)
        for (int l = 0; l < B; ++l) out.orbitTrap[l] = std::sqrt(f.trap[l]);
    if constexpr (Trap == 2)
        for (int l = 0; l < B; ++l) out.orbitTrap[l] = f.trap[l];
}

/// The culling bound of kBoundBatch blocks (julia_batch.h, evaluateBounds): the
/// orbit of each centre with the penalty ∏ (1 + r |z'_n| / |z_n|)^(k−1) of its
/// running lanes (the formula's penalty), frozen at the bailout (the freeze radius
/// in escape mode).
template <typename Form, bool Escape>
HAMILTON_INLINE void runBounds(const KernelParams<double>& k, const Form& form, const BoundPoints& in, double r,
                               BoundResult& out)
{
    constexpr int N = kBoundBatch;
    Lanes<double, N> bufA, bufB;
    startLanes(k, in.x, in.y, in.z, bufA);
    alignas(64) double penalty[N];
    for (int l = 0; l < N; ++l) penalty[l] = 1.0;
    const auto grow = [&](const Lanes<double, N>& a) HAMILTON_INLINE_LAMBDA {
        for (int l = 0; l < N; ++l) {
            const double dz2 = a.dw[l] * a.dw[l] + a.dx[l] * a.dx[l] + a.dy[l] * a.dy[l] + a.dz[l] * a.dz[l];
            const double z2 = a.zw[l] * a.zw[l] + a.zx[l] * a.zx[l] + a.zy[l] * a.zy[l] + a.zz[l] * a.zz[l];
            const double growth = 1.0 + r * std::sqrt(dz2 / z2);
            const double factor = form.penalty(growth);
            penalty[l] = a.stop[l] == 0.0 ? penalty[l] * factor : penalty[l];
        }
    };
    const Lanes<double, N>* last = &bufA;
    for (int n = 1; n <= k.maxIterations; n += 2) {
        grow(bufA);
        stepLanes<double, Form, Escape, 0, N>(k, form, bufA, bufB, double(n));
        last = &bufB;
        if (!anyRunning(bufB) || n + 1 > k.maxIterations) break;
        grow(bufB);
        stepLanes<double, Form, Escape, 0, N>(k, form, bufB, bufA, double(n + 1));
        last = &bufA;
        if (!anyRunning(bufA)) break;
    }
    const Lanes<double, N>& f = *last;
    for (int l = 0; l < N; ++l) {
        const double zn = std::sqrt(f.zw[l] * f.zw[l] + f.zx[l] * f.zx[l] + f.zy[l] * f.zy[l] + f.zz[l] * f.zz[l]);
        const double dzn = std::sqrt(f.dw[l] * f.dw[l] + f.dx[l] * f.dx[l] + f.dy[l] * f.dy[l] + f.dz[l] * f.dz[l]);
        const double lnz = std::log(zn);
        const double kn = zn * (lnz - k.logBailout) / dzn;
        out.toKN[l] = kn > 0 ? kn / penalty[l] : kn;
        const bool escaped = f.stop[l] > 0.0;
        const double v = Escape ? kn : 0.5 * zn * lnz / dzn;
        out.value[l] = !escaped && !Escape ? -std::numeric_limits<double>::infinity() : v > 0 ? v / penalty[l] : v;
    }
}

/// Calls fn with the formula of `k` (formula.h's withFormula, from the kernel's copy).
template <typename T, typename Fn>
HAMILTON_INLINE void withKernelFormula(const KernelParams<T>& k, Fn&& fn)
{
    if (k.algebra == Algebra::Hypercomplex) {
        switch (k.formula) {
        case Formula::Z2: fn(HyperSquareFormula{}); return;
        case Formula::Z3: fn(HyperCubeFormula{}); return;
        default: fn(HyperFunctionFormula{k.formula, {k.exponent[0], k.exponent[1]}}); return;
        }
    }
    switch (k.formula) {
    case Formula::Z3: fn(CubeFormula{}); return;
    case Formula::Zn: fn(PowerFormula{double(k.power)}); return;
    default: break; // Z2; the functions are hypercomplex only
    }
    fn(SquareFormula{});
}

template <typename T, int Trap>
HAMILTON_INLINE void dispatchTrap(const KernelParams<T>& k, const BatchPoints<T>& in, BatchResult<T>& out)
{
    withKernelFormula(k, [&](const auto& form) HAMILTON_INLINE_LAMBDA {
        using Form = std::decay_t<decltype(form)>;
        if (k.escapeMode) run<T, Form, true, Trap>(k, form, in, out);
        else run<T, Form, false, Trap>(k, form, in, out);
    });
}

template <typename T>
HAMILTON_INLINE void dispatch(const KernelParams<T>& k, const BatchPoints<T>& in, BatchResult<T>& out)
{
    if (k.trap == 1) dispatchTrap<T, 1>(k, in, out);
    else if (k.trap == 2) dispatchTrap<T, 2>(k, in, out);
    else dispatchTrap<T, 0>(k, in, out);
}

} // namespace

HAMILTON_CLONES void evaluateBatch(const KernelParams<float>& k, const BatchPoints<float>& in,
                                   BatchResult<float>& out)
{
    dispatch(k, in, out);
}

HAMILTON_CLONES void evaluateBatch(const KernelParams<double>& k, const BatchPoints<double>& in,
                                   BatchResult<double>& out)
{
    dispatch(k, in, out);
}

HAMILTON_CLONES void evaluateBounds(const KernelParams<double>& k, const BoundPoints& in, double r,
                                    BoundResult& out)
{
    withKernelFormula(k, [&](const auto& form) HAMILTON_INLINE_LAMBDA {
        using Form = std::decay_t<decltype(form)>;
        if (k.escapeMode) runBounds<Form, true>(k, form, in, r, out);
        else runBounds<Form, false>(k, form, in, r, out);
    });
}

HAMILTON_CLONES void logArray(const float* x, float* out, int n)
{
    alignas(64) float a[B], r[B];
    for (int i = 0; i < n; i += B) {
        const int m = n - i < B ? n - i : B;
        for (int l = 0; l < B; ++l) a[l] = l < m ? x[i + l] : 1.0f;
        logLanes(a, r);
        for (int l = 0; l < m; ++l) out[i + l] = r[l];
    }
}

} // namespace hamilton::fractal
