/// \file denoise.cpp
/// The à-trous filter of the frame's visibilities (denoise.h). Planar floats, one
/// pass at a time from one set of planes into the other, rows in parallel; within a
/// row, tap by tap over the row's pixels in branch-free loops that the compiler
/// vectorises (a pixel at a time, with a branch per tap, took 3× as long).

#include "render/denoise.h"

#include "util/error.h"
#include "util/parallel.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace hamilton::render {

namespace {

constexpr int kTerms = VisibilityPlanes::kTerms;
constexpr float kSigmaLuminance = 4.0f;
constexpr float kLuminanceEpsilon = 1e-3f;

/// f(y) for every row y of [0, height), rows in parallel.
template <typename F>
void forRows(int height, const F& f)
{
    tbb::parallel_for(tbb::blocked_range<int>(0, height, 4), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y != r.end(); ++y) f(y);
    });
}

inline float luminance(float r, float g, float b) { return 0.2126f * r + 0.7152f * g + 0.0722f * b; }

/// exp(x) for x ≤ 0, to about 2·10⁻⁴ relative (a weight's accuracy; far cheaper than
/// std::exp, vectorisable, and the same bits on every machine): 2^(x log2 e) as
/// 2^i · p(f), p a cubic fit of 2^f on [0, 1); below 2^−126 it stays at 2^−126 · p.
inline float weightExp(float x)
{
    const float t = std::max(x * 1.44269504f, -126.0f);
    const std::int32_t i = std::int32_t(t + 127.0f) - 127; // floor: t + 127 > 0 truncates down
    const float f = t - float(i);
    const float p = 1.0f + f * (0.69583356f + f * (0.22606716f + f * 0.078024521f));
    // __builtin_bit_cast (C++20's std::bit_cast, in GCC and clang): a memcpy here kept
    // the loops from vectorising.
    return __builtin_bit_cast(float, __builtin_bit_cast(std::int32_t, p) + i * (1 << 23));
}

/// max(0, c)^64 by six squarings.
inline float normalWeight(float c)
{
    float w = std::max(0.0f, c);
    w *= w;
    w *= w;
    w *= w;
    w *= w;
    w *= w;
    w *= w;
    return w;
}

/// One set of the filter's planes: each term's visibility and its variance.
struct Layer {
    std::array<ScratchPlane, kTerms> v, var;
    void resize(std::size_t n)
    {
        for (ScratchPlane& p : v) p.resize(n);
        for (ScratchPlane& p : var) p.resize(n);
    }
};

/// What a pass reads: each term's visibility and variance planes.
struct LayerView {
    const float* v[kTerms];
    const float* var[kTerms];
};

LayerView viewOf(const std::array<ScratchPlane, kTerms>& v, const std::array<ScratchPlane, kTerms>& var)
{
    return {{v[0].data(), v[1].data()}, {var[0].data(), var[1].data()}};
}

/// The guides, read by every pass: normal, position, the footprint's inverse and,
/// per term, 1 where it takes part, else 0; per row, the span [first, last) of the
/// pixels where any term takes part (a pass filters only those: the others keep their
/// values, as a pixel without a valid term does anyway).
struct Guides {
    const float *nx, *ny, *nz, *px, *py, *pz;
    ScratchPlane invFoot;
    std::array<ScratchPlane, kTerms> valid;
    std::vector<int> first, last;
};

/// A row's running sums (per thread).
struct RowSums {
    std::vector<float> geo, invSigma[kTerms], sum[kTerms], weight[kTerms], var[kTerms];
    void resize(std::size_t w)
    {
        geo.resize(w);
        for (int t = 0; t < kTerms; ++t) {
            invSigma[t].resize(w);
            sum[t].resize(w);
            weight[t].resize(w);
            var[t].resize(w);
        }
    }
};

// The row loops, over x ∈ [x0, x1), as functions of restrict pointers: without the
// promise that their planes do not overlap GCC did not vectorise them.

/// geo = h · max(0, n_p·n_q)^64 · exp(−|n_p·(P_q − P_p)| / f_p) (denoise.h); p-side
/// planes `n`, `pos`, q-side `qn`, `qpos`, each x, y, z.
void geometryWeights(const float* __restrict nx, const float* __restrict ny, const float* __restrict nz,
                     const float* __restrict px, const float* __restrict py, const float* __restrict pz,
                     const float* __restrict qnx, const float* __restrict qny, const float* __restrict qnz,
                     const float* __restrict qpx, const float* __restrict qpy, const float* __restrict qpz,
                     const float* __restrict invFoot, float h, float* __restrict geo, int x0, int x1)
{
    for (int x = x0; x < x1; ++x) {
        const float wn = normalWeight(nx[x] * qnx[x] + ny[x] * qny[x] + nz[x] * qnz[x]);
        const float plane =
            std::fabs(nx[x] * (qpx[x] - px[x]) + ny[x] * (qpy[x] - py[x]) + nz[x] * (qpz[x] - pz[x]));
        geo[x] = h * wn * weightExp(-plane * invFoot[x]);
    }
}

/// One tap's share of a term: its weight geo · valid_q · exp(−|V_p − V_q| / (4σ_p + ε))
/// added to the sums of V, of the weight and of weight² · σ²_q.
void accumulateTap(const float* __restrict vp, const float* __restrict vq, const float* __restrict varq,
                   const float* __restrict validq, const float* __restrict invSigma, const float* __restrict geo,
                   float* __restrict sum, float* __restrict weight, float* __restrict var, int x0, int x1)
{
    for (int x = x0; x < x1; ++x) {
        const float w = geo[x] * validq[x] * weightExp(-std::fabs(vq[x] - vp[x]) * invSigma[x]);
        sum[x] += w * vq[x];
        weight[x] += w;
        var[x] += w * w * varq[x];
    }
}

/// One pass with taps `step` pixels apart, from `in` into `out`.
void filterPass(const Guides& g, int width, int height, int step, const LayerView& in, Layer& out)
{
    static constexpr float kKernel[3] = {0.25f, 0.5f, 0.25f};
    tbb::enumerable_thread_specific<RowSums> scratch;
    forRows(height, [&](int y) {
        RowSums& s = scratch.local();
        s.resize(std::size_t(width));
        const std::size_t row = std::size_t(y) * std::size_t(width);
        const int lo = g.first[std::size_t(y)], hi = g.last[std::size_t(y)];
        for (int t = 0; t < kTerms; ++t) {
            const float* var = in.var[t] + row;
            for (int x = lo; x < hi; ++x) {
                s.invSigma[t][x] = 1.0f / (kSigmaLuminance * std::sqrt(std::max(0.0f, var[x])) + kLuminanceEpsilon);
                s.sum[t][x] = 0;
                s.weight[t][x] = 0;
                s.var[t][x] = 0;
            }
        }
        for (int dy = -1; dy <= 1; ++dy) {
            const int qy = y + dy * step;
            if (qy < 0 || qy >= height) continue;
            for (int dx = -1; dx <= 1; ++dx) {
                const int off = dx * step;
                const int x0 = std::max(lo, -off), x1 = std::min(hi, width - off);
                if (x0 >= x1) continue;
                const float h = kKernel[dx + 1] * kKernel[dy + 1];
                // Signed offsets: the loops' indices then evolve affinely (an unsigned
                // wrap-around kept GCC from vectorising them).
                const std::ptrdiff_t p0 = std::ptrdiff_t(row), q0 = std::ptrdiff_t(qy) * width + off;
                float* geo = s.geo.data();
                if (dx == 0 && dy == 0) {
                    for (int x = x0; x < x1; ++x) geo[x] = h;
                } else {
                    geometryWeights(g.nx + p0, g.ny + p0, g.nz + p0, g.px + p0, g.py + p0, g.pz + p0, g.nx + q0,
                                    g.ny + q0, g.nz + q0, g.px + q0, g.py + q0, g.pz + q0, g.invFoot.data() + p0, h,
                                    geo, x0, x1);
                }
                for (int t = 0; t < kTerms; ++t)
                    accumulateTap(in.v[t] + p0, in.v[t] + q0, in.var[t] + q0, g.valid[t].data() + q0,
                                  s.invSigma[t].data(), geo, s.sum[t].data(), s.weight[t].data(), s.var[t].data(), x0,
                                  x1);
            }
        }
        for (int t = 0; t < kTerms; ++t) {
            const float* valid = g.valid[t].data() + row;
            const float *vIn = in.v[t] + row, *varIn = in.var[t] + row;
            float *vOut = out.v[t].data() + row, *varOut = out.var[t].data() + row;
            const float *sum = s.sum[t].data(), *weight = s.weight[t].data(), *var = s.var[t].data();
            // Outside the span the values stay.
            std::copy(vIn, vIn + lo, vOut);
            std::copy(varIn, varIn + lo, varOut);
            std::copy(vIn + hi, vIn + width, vOut + hi);
            std::copy(varIn + hi, varIn + width, varOut + hi);
            for (int x = lo; x < hi; ++x) {
                const bool filtered = valid[x] > 0 && weight[x] > 0;
                const float inv = filtered ? 1.0f / weight[x] : 0.0f;
                vOut[x] = filtered ? sum[x] * inv : vIn[x];
                varOut[x] = filtered ? var[x] * inv * inv : varIn[x];
            }
        }
    });
}

} // namespace

void VisibilityPlanes::reshape(int width_, int height_)
{
    width = width_;
    height = height_;
    const std::size_t n = pixelCount();
    for (int t = 0; t < kTerms; ++t) {
        for (ScratchPlane& p : open[t]) p.resize(n);
        visibility[t].resize(n);
        variance[t].resize(n);
    }
}

std::size_t denoisePixelBytes()
{
    // The framebuffer's raw planes and their halves in the EXR buffer, VisibilityPlanes
    // (open RGB, visibility, variance per term), the filter's two layers, the guides'
    // footprint and validity.
    const std::size_t raw = 3;
    const std::size_t planes = std::size_t(kTerms) * 5;
    const std::size_t layers = 2 * std::size_t(kTerms) * 2;
    const std::size_t guides = 1 + std::size_t(kTerms);
    return (raw + planes + layers + guides) * sizeof(float) + 3 * 2;
}

void denoiseFrame(Framebuffer& fb, const VisibilityPlanes& planes, float pixelSize, float exposureScale)
{
    if (planes.width != fb.width || planes.height != fb.height)
        throw ValueError("denoise: the visibility planes are " + std::to_string(planes.width) + "x" +
                         std::to_string(planes.height) + ", the frame " + std::to_string(fb.width) + "x" +
                         std::to_string(fb.height));
    const std::size_t n = fb.pixelCount();
    const int width = fb.width, height = fb.height;

    // Which terms take part where: a hit (a finite depth) whose term is open (open > 0).
    Guides g{fb.plane(Channel::NX).data(), fb.plane(Channel::NY).data(), fb.plane(Channel::NZ).data(),
             fb.plane(Channel::PX).data(), fb.plane(Channel::PY).data(), fb.plane(Channel::PZ).data(),
             {}, {}, std::vector<int>(std::size_t(height)), std::vector<int>(std::size_t(height))};
    g.invFoot.resize(n); // every value is written below
    for (ScratchPlane& v : g.valid) v.resize(n);
    const Plane& depth = fb.plane(Channel::Z);
    forRows(height, [&](int y) {
        int first = width, last = 0;
        for (int x = 0; x < width; ++x) {
            const std::size_t i = fb.index(x, y);
            const bool hit = depth[i] < kFarDepth;
            // A plane distance of one pixel's footprint at p weighs 1/e: taps on the
            // surface's own plane count at any step, another fold a few footprints off does not.
            g.invFoot[i] = 1.0f / std::max(1e-12f, depth[i] * pixelSize);
            bool any = false;
            for (int t = 0; t < kTerms; ++t) {
                const bool valid =
                    hit && luminance(planes.open[t][0][i], planes.open[t][1][i], planes.open[t][2][i]) > 0;
                g.valid[t][i] = valid ? 1.0f : 0.0f;
                any = any || valid;
            }
            if (any) {
                first = std::min(first, x);
                last = x + 1;
            }
        }
        g.first[std::size_t(y)] = std::min(first, last);
        g.last[std::size_t(y)] = last;
    });

    // Pass 0 reads the renderer's planes; the passes then alternate between a and b.
    Layer a, b;
    a.resize(n);
    b.resize(n);
    LayerView in = viewOf(planes.visibility, planes.variance);
    Layer* out = &a;
    for (int pass = 0; pass < kDenoiseIterations; ++pass) {
        filterPass(g, width, height, 1 << pass, in, *out);
        in = viewOf(out->v, out->var);
        out = out == &a ? &b : &a;
    }

    // The frame put back together: R, G, B change by each term's open value times
    // its visibility's change; the raw planes keep the beauty before.
    forRows(height, [&](int y) {
        for (int x = 0; x < width; ++x) {
            const std::size_t i = fb.index(x, y);
            for (int c = 0; c < 3; ++c) {
                const float raw = fb.planes[c][i];
                fb.planes[int(Channel::RawR) + c][i] = raw;
                float delta = 0;
                for (int t = 0; t < kTerms; ++t)
                    delta += g.valid[t][i] * planes.open[t][c][i] * (in.v[t][i] - planes.visibility[t][i]);
                fb.planes[c][i] = raw + delta * exposureScale;
            }
        }
    });
    fb.denoised = true;
}

} // namespace hamilton::render
