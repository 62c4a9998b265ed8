#pragma once
/// \file julia_batch.h
/// The batched Julia kernel: kBatchSize points at once, in structure-of-arrays form,
/// written so that GCC vectorises every lane loop (no early exit inside a lane loop:
/// lanes that escaped are frozen by selects; the batch stops when every lane has).
/// It performs the operations of the scalar reference kernel (julia.h) in the same
/// order; in double it matches it to rounding (FMA contraction in the AVX2 clone is
/// the only difference), in float to float precision. The builder uses float, and
/// double where float could overflow (see needsDouble). The implementation
/// (julia_batch.cpp) is compiled three times, for AVX-512, AVX2 + FMA and baseline
/// x86-64, and picks one at load time (GCC target_clones); the first two give
/// bitwise the same results.
///
/// Per point it returns the signed value that the volume stores before subtracting
/// ε (distance mode: the distance estimate ½ |z| ln|z| / |z'| when the point escapes,
/// the interior distance min(0, |z_N| ln(|z_N| / R) / |z'_N|) otherwise; escape mode:
/// |z_N| ln(|z_N| / R) / |z'_N| after exactly N steps), the smooth escape count, and
/// the step at which it escaped (0: never); with a trap (KernelParams::setTrap), also
/// the orbit trap of julia.h. The trap is a template switch of the kernel: without one
/// the other results are computed by exactly the same instructions as before it existed.

#include "core/params.h"
#include "fractal/julia.h"

#include <cstdint>

namespace hamilton::fractal {

/// Points per batch: a 4³ block of voxels.
inline constexpr int kBatchSize = 64;

/// The constants of one fractal, in the kernel's precision.
template <typename T>
struct KernelParams {
    T c[4] = {0, 0, 0, 0};       ///< Julia constant (w, x, y, z)
    T slice = 0;                 ///< w of the 3D slice
    T left[4] = {1, 0, 0, 0};    ///< slice rotation p4 ↦ l · p4 · r
    T right[4] = {1, 0, 0, 0};
    bool identitySlice = true;
    Formula formula = Formula::Z2; ///< fractal/formula.h
    T power = 2;                 ///< n of the zn formula
    Algebra algebra = Algebra::Quaternion;
    double exponent[2] = {2, 0}; ///< the hypercomplex pwr formula's exponent (re, im)
    T derivativeStart = 1;       ///< z'₀ (the formula's derivativeStart)
    bool escapeMode = false;     ///< SurfaceMode::Escape
    int maxIterations = 10;
    T bailout = 4;               ///< R
    T freeze2 = T(1e12);         ///< F² (escape mode: the formula's escapeFreezeRadius, formula.h)
    T bailout2 = 16;             ///< R²
    T logBailout = 0;            ///< ln R
    T invLogDegree = 0;          ///< 1 / ln k, k the formula's degree
    int trap = 0;                ///< orbit trap: 0 none, 1 point, 2 plane
    /// Compute the smooth escape count (smoothIterations); off, that output is
    /// unspecified and the distance is computed by the same instructions.
    bool smoothCount = true;
    T trapPoint[4] = {0, 0, 0, 0};
    T trapNormal[4] = {1, 0, 0, 0}; ///< unit

    static KernelParams make(const FractalParams& f);
    /// Asks for the orbit trap `t` (normal already unit).
    void setTrap(const OrbitTrap& t);
};

/// Input points, world units.
template <typename T>
struct alignas(64) BatchPoints {
    T x[kBatchSize];
    T y[kBatchSize];
    T z[kBatchSize];
};

/// Per-point results.
template <typename T>
struct alignas(64) BatchResult {
    T distance[kBatchSize];         ///< signed value before ε (world units; see above)
    T smoothIterations[kBatchSize]; ///< continuous escape count; max_iterations if never
    T escapeStep[kBatchSize];       ///< step (1..N) at which |z| > R first; 0: never
    T orbitTrap[kBatchSize];        ///< min trap distance over the orbit (written only with a trap)
};

/// Evaluates all kBatchSize points (pad unused lanes with any finite point).
void evaluateBatch(const KernelParams<float>& k, const BatchPoints<float>& in, BatchResult<float>& out);
void evaluateBatch(const KernelParams<double>& k, const BatchPoints<double>& in,
                   BatchResult<double>& out);

/// Blocks per call of evaluateBounds: the eight 4³ sub-blocks of a leaf.
inline constexpr int kBoundBatch = 8;

/// Block centres for evaluateBounds, world units.
struct alignas(64) BoundPoints {
    double x[kBoundBatch];
    double y[kBoundBatch];
    double z[kBoundBatch];
};

/// The culling bound of each block (the builder's blockValue, culling.cpp).
struct alignas(64) BoundResult {
    double value[kBoundBatch]; ///< stored value before ε at the centre over the orbit penalty; −∞ in K_N
    double toKN[kBoundBatch];  ///< penalised linearised distance to K_N
};

/// The volume builder's culling bound (culling.cpp, blockValue) for kBoundBatch
/// blocks of half-diagonal r at once, in double, lanes frozen by selects like
/// evaluateBatch; the same formula as blockValue (to rounding: FMA contraction in
/// the AVX2 clone). Pad unused lanes with any finite point.
void evaluateBounds(const KernelParams<double>& k, const BoundPoints& in, double r, BoundResult& out);

/// True when |z'|² may leave the float range within max_iterations (the builder then
/// uses the double kernel): the product over the orbit's steps of k |z|^(k−1), with
/// |z| ≤ R before escape and, in escape mode, |z| ≤ F^(1/k^i) at step i from the
/// end (F the formula's escapeFreezeRadius, formula.h), above 10^18.5; k the
/// formula's degree. In escape mode also when |z|² after the last step, up to F^(2k),
/// may leave it.
bool needsDouble(const FractalParams& f);

/// ln x for float, vectorisable (Cephes logf: |error| ≤ 2 ulp on normal numbers);
/// ln 0 = −∞, ln ∞ = ∞, negative or NaN → NaN. Denormals are inaccurate but ≤ −87.
void logArray(const float* x, float* out, int n);

} // namespace hamilton::fractal
