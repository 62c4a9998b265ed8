#pragma once
/// \file kernel_testing.h
/// The batched kernel against the scalar one, shared by the formula tests.

#include "core/params.h"
#include "fractal/julia.h"
#include "fractal/julia_batch.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

namespace hamilton::fractal::testing {

/// Evaluates `batches` batches of points uniform in [−1.5, 1.5]³ with the double
/// batched kernel and expects each distance within 1e-9 relative of the scalar
/// kernel's: the lanes run the same formula text (formula.h), and only FMA
/// contraction in the AVX2/AVX-512 clones may differ from the scalar build (a few
/// ulps, grown over the steps: 1e-9 is a wide margin). Points on a band boundary
/// (the two escape at different steps) and non-finite distances are skipped.
/// Returns how many points were compared.
inline int expectBatchedDoubleMatchesScalar(const FractalParams& f, int batches, const std::string& what)
{
    const KernelParams<double> k = KernelParams<double>::make(f);
    std::mt19937_64 rng(35);
    std::uniform_real_distribution<double> u(-1.5, 1.5);
    BatchPoints<double> in;
    BatchResult<double> out;
    int compared = 0;
    for (int b = 0; b < batches; ++b) {
        for (int l = 0; l < kBatchSize; ++l) in.x[l] = u(rng), in.y[l] = u(rng), in.z[l] = u(rng);
        evaluateBatch(k, in, out);
        for (int l = 0; l < kBatchSize; ++l) {
            const JuliaSample s = sample(f, Vec3d(in.x[l], in.y[l], in.z[l]));
            const int step = s.escaped ? s.iterations : 0;
            if (int(out.escapeStep[l]) != step) continue; // a point on a band boundary
            const double d = signedDistance(s, f.bailout);
            if (!std::isfinite(d)) continue;
            EXPECT_NEAR(out.distance[l], d, 1e-9 * std::max(std::fabs(d), 1e-3)) << what;
            ++compared;
        }
    }
    return compared;
}

} // namespace hamilton::fractal::testing
