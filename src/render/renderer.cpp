#include "render/renderer.h"

#include "util/check.h"
#include "util/error.h"
#include "util/interrupt.h"
#include "util/memory.h"
#include "util/parallel.h"
#include "fractal/volume.h"
#include "render/accelerator.h"
#include "render/camera.h"
#include "render/denoise.h"
#include "render/direct.h"
#include "render/sampling.h"
#include "render/shading.h"

#include <pmmintrin.h>
#include <x86intrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <type_traits>
#include <utility>
#include <vector>

namespace hamilton::render {

namespace {

constexpr int kTileSize = 16; ///< pixels
constexpr int kRun = 8;       ///< pixels of a row whose primary rays share packets
/// The most occlusion rays per hit (Shader::occlusionSlots: shadow rays of every light
/// and sample, sky or AO rays) that a run makes ahead for its hits, to trace their
/// coherent slots in packets; with more, the shader makes and traces them all itself,
/// one at a time (the same answers).
constexpr std::size_t kPacketSlots = 32;
constexpr float kNoLimit = std::numeric_limits<float>::infinity(); ///< tMax of primary rays

/// Per-tile sums merged into RenderStats.
struct TileStats {
    std::size_t primaryRays = 0, hits = 0;
    ShadeCounters shade;
    unsigned long long pixelCycles = 0;
};

/// Sums over the samples of one pixel, for its framebuffer values.
struct PixelSum {
    Vec3f rgb, normal, position, albedo;
    /// The stochastic terms' sums (ShadeResult), for the denoiser: open RGB, seen as
    /// luminance (the denoiser's visibility is Y(seen) / Y(open)).
    Vec3f ambientOpen, lightOpen;
    float ambientSeen = 0, lightSeen = 0;
    float iterations = 0, zMin = kFarDepth;
    int hits = 0;
    int count = 0;          ///< samples taken
    float lum = 0, lum2 = 0; ///< Σ Y and Σ Y² of the samples' luminance clamped to [0, 1] (adaptive)
};

/// Every pixel's sums while adaptive sampling is on (104 bytes a pixel, 216 MB at
/// 1920×1080), uninitialised: the first pass writes every pixel's, so the pages are
/// first touched by the tiles, in parallel, instead of constructed on one thread
/// (which had cost 3.6 % of the classic still's CPU time, and its wall time twice).
class PixelSums {
public:
    static_assert(std::is_trivially_copyable_v<PixelSum> && std::is_trivially_destructible_v<PixelSum>);
    explicit PixelSums(std::size_t n)
        : mData(n ? static_cast<PixelSum*>(allocateLarge(n * sizeof(PixelSum))) : nullptr), mSize(n)
    {
    }
    ~PixelSums() { freeLarge(mData); }
    PixelSums(const PixelSums&) = delete;
    PixelSums& operator=(const PixelSums&) = delete;
    std::size_t size() const { return mSize; }
    PixelSum& operator[](std::size_t i) { return mData[i]; }
    const PixelSum& operator[](std::size_t i) const { return mData[i]; }

private:
    PixelSum* mData;
    std::size_t mSize;
};

/// Rec. 709 luminance of linear RGB.
inline float luminance(const Vec3f& c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }

/// The adaptive criterion's measure of a sample, in display terms: √Y of its Rec. 709
/// luminance clamped to [0, 1] (a highlight above 1 is as converged as white). The
/// square root is close to the display's encoding (sRGB is about Y^(1/2.2)), so an
/// error is weighed as the eye sees it: the same linear noise counts several times
/// more in a dark hollow than in a highlight, and the dark parts get the samples.
inline float sampleLuminance(const Vec3f& c)
{
    return std::sqrt(std::clamp(luminance(c), 0.0f, 1.0f));
}

/// The samples of a run of up to kRun pixels of a row, traced in packets: slot
/// i·n + k holds sample k of the run's pixel i (n samples per pixel).
struct Run {
    std::vector<Ray> rays;
    std::vector<Hit> hits;
    std::vector<char> found;
    /// The occlusion rays of the run's hits (Shader::occlusionRays), slot · Q + q for
    /// Q = Shader::occlusionSlots(), with their answers: the coherent slots
    /// (Shader::isCoherent) traced in packets of up to 8 (one per slot q and camera
    /// sample, across the run's pixels), the others left for the shader.
    std::vector<Ray> occlusionRays;
    std::vector<float> occlusionMax;
    std::vector<signed char> occlusionAnswers;

    Run(std::size_t slots, std::size_t q)
        : rays(slots), hits(slots), found(slots), occlusionRays(slots * q), occlusionMax(slots * q),
          occlusionAnswers(slots * q, Shader::kToTrace)
    {
    }
};

struct FrameJob {
    const FrameParams& params;
    const Camera& camera;
    const Tracer& tracer;
    const DirectTracer* refiner; ///< non-null: refine volume hits with the analytic estimate
    const Shader& shader;
    const Accelerator* packets; ///< non-null: primary rays go to it in packets of 8
    Framebuffer& fb;          ///< the frame, or the band of its rows being rendered
    std::uint64_t firstPixel; ///< the frame's index of fb's first pixel (first row · width)
    bool cameraInside;
    bool timing;
    /// Adaptive sampling: every pixel's sums, kept between rounds (null when off).
    PixelSums* sums;
    float exposureScale; ///< 2^exposure
    /// A coloured render.background is opaque: A = 1 where it shows (isOpaqueBackground).
    bool opaqueBackground;
    /// render.denoise: each pixel's stochastic terms (denoise.h), else null.
    VisibilityPlanes* visibility;

    /// Adds samples [k0, k1) to the pixels of [x0, x1) × [y0, y1) whose `wanted` flag
    /// is set (an adaptive round), one ray at a time, and rewrites their values.
    void sampleTileMore(Tracer::Context& ctx, int x0, int y0, int x1, int y1, int k0, int k1,
                    const std::vector<char>& wanted, TileStats* ts) const;

    /// Renders the pixels [x0, x1) × [y0, y1) into fb, row by row in runs of kRun.
    void renderTile(Tracer::Context& ctx, int x0, int y0, int x1, int y1, TileStats* ts) const;

private:
    /// The frame's index of pixel (x, y): what seeds its samples, wherever it is stored.
    std::uint64_t pixelOf(int x, int y) const
    {
        return std::uint64_t(y) * std::uint64_t(params.render.width) + std::uint64_t(x);
    }
    /// True when primary rays go in packets (not from inside the solid).
    bool usesPackets() const { return packets && !cameraInside; }
    /// Sample k of pixel (x, y), whose framebuffer index is `pixel`.
    Ray primaryRay(int x, int y, std::uint64_t pixel, int k) const;
    /// Traces the primary and shadow rays of the `count` pixels from (xr, y) into `run`.
    void traceRun(Tracer::Context& ctx, int xr, int y, int count, Run* run, TileStats* ts) const;
    /// Makes the occlusion rays of a packet's hits `hits8` (where `found8`; lane i is
    /// sample ks[i] of pixel pixels[i], stored in run slot slots[i]) into
    /// run->occlusion* and traces the coherent slots in packets.
    void traceOcclusion(Tracer::Context& ctx, const std::uint64_t* pixels, const int* ks, const std::size_t* slots,
                        const Hit* hits8, const bool* found8, int count, Run* run, TileStats* ts) const;
    /// sampleTileMore where primary rays go in packets.
    void sampleTileMorePackets(Tracer::Context& ctx, int x0, int y0, int x1, int y1, int k0, int k1,
                               const std::vector<char>& wanted, TileStats* ts) const;
    /// Renders pixel (x, y) of the run that starts at xr.
    void renderPixel(Tracer::Context& ctx, int x, int y, int xr, const Run& run, TileStats* ts) const;
    /// The hit and shading of sample k of `pixel` along `ray` (slot `slot` of the
    /// run when `fromRun`: traced in packets); false on the background.
    bool traceSample(Tracer::Context& ctx, const Run& run, bool fromRun, std::size_t slot, const Ray& ray,
                     std::uint64_t pixel, int k, TileStats* ts, Hit* hit, ShadeResult* shaded) const;
    /// Adds sample k along `ray` to `sum`.
    void addSample(Tracer::Context& ctx, const Run& run, bool fromRun, std::size_t slot, const Ray& ray,
                   std::uint64_t pixel, int k, TileStats* ts, PixelSum* sum) const;
    /// Refines a volume hit on the analytic estimate (within 2 voxels) and records how far
    /// it moved in hit->surfaceError: the volume's local error, which the shadow and sky
    /// rays must clear as they leave through the volume's surface (no shadow acne).
    void refineHit(const Ray& ray, Hit* hit) const
    {
        const bool found = true;
        refineHits(&ray, &found, 1, hit); // one hit: refine() itself (refineMany)
    }
    /// refineHit of the hits of a packet's `count` rays, where `found` (bitwise the same hits).
    void refineHits(const Ray* rays, const bool* found, int count, Hit* hits) const
    {
        float t0[kRun];
        bool refined[kRun];
        for (int i = 0; i < count; ++i) t0[i] = hits[i].t;
        refiner->refineMany(rays, found, count, 2.0 * tracer.voxelSize(), hits, refined);
        for (int i = 0; i < count; ++i)
            if (found[i]) hits[i].surfaceError = refined[i] ? std::fabs(hits[i].t - t0[i]) : 0.0f;
    }
    /// Writes the averages of a pixel's samples to its framebuffer values.
    void writePixel(std::size_t i, const PixelSum& sum) const;
    /// Writes a pixel's stochastic terms to the visibility planes (render.denoise).
    void writeVisibility(std::size_t i, const PixelSum& sum) const;
};

void FrameJob::renderTile(Tracer::Context& ctx, int x0, int y0, int x1, int y1, TileStats* ts) const
{
    const bool usePackets = usesPackets();
    const std::size_t q = shader.occlusionSlots();
    Run run(usePackets ? std::size_t(kRun * params.render.samples) : 0,
            usePackets && q <= kPacketSlots && shader.hasCoherentSlots() ? q : 0);
    for (int y = y0; y < y1; ++y)
        for (int xr = x0; xr < x1; xr += kRun) {
            const int xEnd = std::min(xr + kRun, x1);
            const unsigned long long cRun = timing && usePackets ? __rdtsc() : 0;
            if (usePackets) traceRun(ctx, xr, y, xEnd - xr, &run, ts);
            for (int x = xr; x < xEnd; ++x) {
                const unsigned long long c0 = timing && !usePackets ? __rdtsc() : 0;
                renderPixel(ctx, x, y, xr, run, ts);
                if (timing && !usePackets) ts->pixelCycles += __rdtsc() - c0;
            }
            if (timing && usePackets) ts->pixelCycles += __rdtsc() - cRun;
        }
}

inline Ray FrameJob::primaryRay(int x, int y, std::uint64_t pixel, int k) const // inline: per sample
{
    // The pixel's Owen-scrambled Sobol' points (sampling.h), one sequence across the
    // first pass and every adaptive round, so each pixel's 2^m samples are stratified.
    float dx, dy;
    pixelSamplePoint(pixelScramble(params.render.seed, pixel), std::uint32_t(k), &dx, &dy);
    if (params.render.filter == PixelFilter::BlackmanHarris) {
        dx = blackmanHarrisOffset(dx);
        dy = blackmanHarrisOffset(dy);
    }
    if (!camera.hasLens()) return camera.ray(double(x) + dx, double(y) + dy);
    // Lens samples: the pixel's R2 points (sampling.h), shifted per pixel.
    float u1, u2;
    r2Point(std::uint32_t(k), random01(params.render.seed, pixel, 0, 2), random01(params.render.seed, pixel, 0, 3), &u1, &u2);
    return camera.ray(double(x) + dx, double(y) + dy, u1, u2);
}

void FrameJob::traceRun(Tracer::Context& ctx, int xr, int y, int count, Run* run, TileStats* ts) const
{
    // The run's primary rays, sample by sample, one packet each: the same
    // hits as one ray at a time (Accelerator::intersect8).
    const int n = params.render.samples;
    Ray rays[kRun];
    Hit hits8[kRun];
    bool found8[kRun];
    for (int k = 0; k < n; ++k) {
        for (int i = 0; i < count; ++i) rays[i] = primaryRay(xr + i, y, pixelOf(xr + i, y), k);
        packets->intersect8(ctx, rays, count, kNoLimit, hits8, found8);
        // Refinement here, before the shadow rays leave the hit: the packet's hits at once.
        if (refiner) refineHits(rays, found8, count, hits8);
        for (int i = 0; i < count; ++i) {
            run->rays[std::size_t(i * n + k)] = rays[i];
            run->hits[std::size_t(i * n + k)] = hits8[i];
            run->found[std::size_t(i * n + k)] = found8[i];
        }
        if (!run->occlusionAnswers.empty()) {
            std::uint64_t pixels[kRun];
            int ks[kRun];
            std::size_t slots[kRun];
            for (int i = 0; i < count; ++i) {
                pixels[i] = pixelOf(xr + i, y);
                ks[i] = k;
                slots[i] = std::size_t(i * n + k);
            }
            traceOcclusion(ctx, pixels, ks, slots, hits8, found8, count, run, ts);
        }
    }
}

void FrameJob::traceOcclusion(Tracer::Context& ctx, const std::uint64_t* pixels, const int* ks,
                              const std::size_t* slots, const Hit* hits8, const bool* found8, int count, Run* run,
                              TileStats* ts) const
{
    const std::size_t q = shader.occlusionSlots();
    const auto base = [&](int i) { return slots[i] * q; };
    for (int i = 0; i < count; ++i)
        if (found8[i])
            shader.occlusionRays(hits8[i], tracer.voxelSize(), pixels[i], ks[i], &run->occlusionRays[base(i)],
                                 &run->occlusionMax[base(i)], &run->occlusionAnswers[base(i)]);
    for (std::size_t slot = 0; slot < q; ++slot) {
        if (!shader.isCoherent(slot)) continue; // the shader traces it, one ray at a time
        Ray rays[kRun];
        float tMax[kRun];
        int lane[kRun];
        int m = 0;
        for (int i = 0; i < count; ++i) {
            if (!found8[i] || run->occlusionAnswers[base(i) + slot] != Shader::kToTrace) continue;
            rays[m] = run->occlusionRays[base(i) + slot];
            tMax[m] = run->occlusionMax[base(i) + slot];
            lane[m++] = i;
        }
        if (m == 0) continue;
        bool occluded[kRun];
        packets->occluded8(ctx, rays, tMax, m, occluded);
        ts->shade.shadowRays += std::size_t(m); // coherent slots are hard-light shadow rays
        for (int j = 0; j < m; ++j)
            run->occlusionAnswers[base(lane[j]) + slot] = occluded[j] ? Shader::kOccluded : Shader::kOpen;
    }
}

void FrameJob::renderPixel(Tracer::Context& ctx, int x, int y, int xr, const Run& run, TileStats* ts) const
{
    const int n = params.render.samples;
    const std::uint64_t pixel = pixelOf(x, y);
    PixelSum sum;
    for (int k = 0; k < n; ++k) {
        const std::size_t slot = std::size_t((x - xr) * n + k);
        const Ray ray = usesPackets() ? run.rays[slot] : primaryRay(x, y, pixel, k);
        addSample(ctx, run, usesPackets(), slot, ray, pixel, k, ts, &sum);
    }
    ts->primaryRays += std::size_t(n);
    ts->hits += std::size_t(sum.hits);
    writePixel(pixel - firstPixel, sum);
    if (sums) (*sums)[pixel] = sum;
}

void FrameJob::sampleTileMore(Tracer::Context& ctx, int x0, int y0, int x1, int y1, int k0, int k1,
                          const std::vector<char>& wanted, TileStats* ts) const
{
    if (usesPackets()) {
        sampleTileMorePackets(ctx, x0, y0, x1, y1, k0, k1, wanted, ts);
        return;
    }
    const Run none(0, 0);
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
            const std::uint64_t pixel = pixelOf(x, y);
            if (!wanted[pixel]) continue;
            const unsigned long long c0 = timing ? __rdtsc() : 0;
            PixelSum& sum = (*sums)[pixel];
            const int hits0 = sum.hits;
            for (int k = k0; k < k1; ++k) addSample(ctx, none, false, 0, primaryRay(x, y, pixel, k), pixel, k, ts, &sum);
            ts->primaryRays += std::size_t(k1 - k0);
            ts->hits += std::size_t(sum.hits - hits0);
            writePixel(pixel - firstPixel, sum);
            if (timing) ts->pixelCycles += __rdtsc() - c0;
        }
}

void FrameJob::sampleTileMorePackets(Tracer::Context& ctx, int x0, int y0, int x1, int y1, int k0, int k1,
                                     const std::vector<char>& wanted, TileStats* ts) const
{
    // A row's new samples, pixel by pixel and k ascending (each pixel's sums add them
    // in sampleTileMore's order), cut into packets of kRun: a pixel's own samples are
    // the most coherent rays there are. The same hits as one ray at a time
    // (Accelerator::intersect8, refineHits), so the same pixels, bitwise.
    const std::size_t q = shader.occlusionSlots();
    Run run(kRun, q <= kPacketSlots && shader.hasCoherentSlots() ? q : 0);
    std::vector<std::pair<int, int>> row; // (x, k) of the row's new samples
    row.reserve(std::size_t(x1 - x0) * std::size_t(k1 - k0));
    std::uint64_t pixels[kRun];
    int ks[kRun];
    std::size_t slots[kRun];
    Hit hits8[kRun];
    bool found8[kRun];
    for (int y = y0; y < y1; ++y) {
        const unsigned long long c0 = timing ? __rdtsc() : 0;
        row.clear();
        for (int x = x0; x < x1; ++x)
            if (wanted[pixelOf(x, y)])
                for (int k = k0; k < k1; ++k) row.emplace_back(x, k);
        for (std::size_t first = 0; first < row.size(); first += kRun) {
            const int m = int(std::min<std::size_t>(kRun, row.size() - first));
            for (int i = 0; i < m; ++i) {
                const auto [x, k] = row[first + std::size_t(i)];
                pixels[i] = pixelOf(x, y);
                ks[i] = k;
                slots[i] = std::size_t(i);
                run.rays[std::size_t(i)] = primaryRay(x, y, pixels[i], k);
            }
            packets->intersect8(ctx, run.rays.data(), m, kNoLimit, hits8, found8);
            if (refiner) refineHits(run.rays.data(), found8, m, hits8);
            for (int i = 0; i < m; ++i) {
                run.hits[std::size_t(i)] = hits8[i];
                run.found[std::size_t(i)] = found8[i];
            }
            if (!run.occlusionAnswers.empty()) traceOcclusion(ctx, pixels, ks, slots, hits8, found8, m, &run, ts);
            for (int i = 0; i < m; ++i) {
                PixelSum& sum = (*sums)[pixels[i]];
                const int hits0 = sum.hits;
                addSample(ctx, run, true, std::size_t(i), run.rays[std::size_t(i)], pixels[i], ks[i], ts, &sum);
                ts->hits += std::size_t(sum.hits - hits0);
                if (ks[i] == k1 - 1) { // the pixel's last new sample
                    ts->primaryRays += std::size_t(k1 - k0);
                    writePixel(pixels[i] - firstPixel, sum);
                }
            }
        }
        if (timing) ts->pixelCycles += __rdtsc() - c0;
    }
}

void FrameJob::addSample(Tracer::Context& ctx, const Run& run, bool fromRun, std::size_t slot, const Ray& ray,
                         std::uint64_t pixel, int k, TileStats* ts, PixelSum* sum) const
{
    Hit hit;
    ShadeResult shaded;
    ++sum->count;
    if (!traceSample(ctx, run, fromRun, slot, ray, pixel, k, ts, &hit, &shaded)) {
        const Vec3f background(params.render.background);
        sum->rgb += background;
        if (sums) {
            const float l = sampleLuminance(background * exposureScale);
            sum->lum += l;
            sum->lum2 += l * l;
        }
        return;
    }
    ++sum->hits;
    sum->rgb += shaded.color;
    if (visibility) {
        sum->ambientOpen += shaded.ambientOpen;
        sum->ambientSeen += luminance(shaded.ambientSeen);
        sum->lightOpen += shaded.lightOpen;
        sum->lightSeen += luminance(shaded.lightSeen);
    }
    sum->albedo += shaded.albedo;
    sum->normal += hit.normal;
    sum->position += hit.position;
    sum->iterations += hit.iterations;
    sum->zMin = std::min(sum->zMin, hit.t);
    if (sums) {
        const float l = sampleLuminance(shaded.color * exposureScale);
        sum->lum += l;
        sum->lum2 += l * l;
    }
}

bool FrameJob::traceSample(Tracer::Context& ctx, const Run& run, bool fromRun, std::size_t slot, const Ray& ray,
                           std::uint64_t pixel, int k, TileStats* ts, Hit* hit, ShadeResult* shaded) const
{
    if (cameraInside) {
        // The camera is embedded in the solid: the surface is at the lens,
        // unlit (no light reaches the inside).
        hit->t = 0;
        hit->position = ray.origin;
        hit->normal = -ray.direction;
        shaded->albedo = shader.coloring().insideAlbedo();
        shaded->color = shaded->albedo * float(params.material.ambient);
        return true;
    }
    if (fromRun) {
        if (!run.found[slot]) return false;
        *hit = run.hits[slot];
        // Refined and its occlusion rays traced above, in packets (when they are few).
        if (run.occlusionAnswers.empty()) {
            *shaded = shader.shade(*hit, ray, tracer, ctx, pixel, k, &ts->shade);
        } else {
            const std::size_t at = slot * shader.occlusionSlots();
            const Shader::Occlusion traced{run.occlusionRays.data() + at, run.occlusionMax.data() + at,
                                           run.occlusionAnswers.data() + at};
            *shaded = shader.shade(*hit, ray, tracer, ctx, pixel, k, &ts->shade, &traced);
        }
        return true;
    }
    if (!tracer.intersect(ctx, ray, 0.0f, kNoLimit, hit)) return false;
    // Refinement: the analytic root within 2 voxels of the volume's.
    if (refiner) refineHit(ray, hit);
    *shaded = shader.shade(*hit, ray, tracer, ctx, pixel, k, &ts->shade);
    return true;
}

void FrameJob::writePixel(std::size_t i, const PixelSum& sum) const
{
    const float invN = 1.0f / float(sum.count);
    if (exposureScale != 1.0f) {
        // render.exposure: the beauty only (not alpha, not the AOVs).
        fb.plane(Channel::R)[i] = sum.rgb.x * invN * exposureScale;
        fb.plane(Channel::G)[i] = sum.rgb.y * invN * exposureScale;
        fb.plane(Channel::B)[i] = sum.rgb.z * invN * exposureScale;
    } else {
        fb.plane(Channel::R)[i] = sum.rgb.x * invN;
        fb.plane(Channel::G)[i] = sum.rgb.y * invN;
        fb.plane(Channel::B)[i] = sum.rgb.z * invN;
    }
    // A is the samples' coverage over a transparent (black) background, 1 over an
    // opaque one: never colour in a transparent pixel, which an "over" adds as a veil.
    fb.plane(Channel::A)[i] = opaqueBackground ? 1.0f : float(sum.hits) * invN;
    if (sum.hits > 0) {
        const float invH = 1.0f / float(sum.hits);
        const float nl = length(sum.normal);
        const Vec3f nn = nl > 0 ? sum.normal / nl : Vec3f(0, 0, 0);
        fb.plane(Channel::Z)[i] = sum.zMin;
        fb.plane(Channel::NX)[i] = nn.x;
        fb.plane(Channel::NY)[i] = nn.y;
        fb.plane(Channel::NZ)[i] = nn.z;
        fb.plane(Channel::PX)[i] = sum.position.x * invH;
        fb.plane(Channel::PY)[i] = sum.position.y * invH;
        fb.plane(Channel::PZ)[i] = sum.position.z * invH;
        fb.plane(Channel::AlbedoR)[i] = sum.albedo.x * invH;
        fb.plane(Channel::AlbedoG)[i] = sum.albedo.y * invH;
        fb.plane(Channel::AlbedoB)[i] = sum.albedo.z * invH;
        fb.plane(Channel::Iterations)[i] = sum.iterations * invH;
    } else {
        fb.plane(Channel::Z)[i] = kFarDepth;
        for (int c = int(Channel::NX); c <= int(Channel::Iterations); ++c) fb.planes[c][i] = 0.0f;
    }
    if (visibility) writeVisibility(i, sum);
}

void FrameJob::writeVisibility(std::size_t i, const PixelSum& sum) const
{
    const float invN = 1.0f / float(sum.count);
    const Vec3f open[VisibilityPlanes::kTerms] = {sum.ambientOpen, sum.lightOpen};
    const float seen[VisibilityPlanes::kTerms] = {sum.ambientSeen, sum.lightSeen};
    const float raysPerHit[VisibilityPlanes::kTerms] = {float(shader.aoRays()), float(shader.shadowRaysPerHit())};
    for (int t = 0; t < VisibilityPlanes::kTerms; ++t) {
        for (int c = 0; c < 3; ++c) visibility->open[t][c][i] = open[t][c] * invN;
        const float yOpen = luminance(open[t]);
        const float v = yOpen > 0 ? std::clamp(seen[t] / yOpen, 0.0f, 1.0f) : 1.0f;
        visibility->visibility[t][i] = v;
        // The binomial variance of the pixel's K rays (denoise.h), kept off 0 and 1.
        const float k = float(sum.hits) * raysPerHit[t];
        const float m = (k * v + 0.5f) / (k + 1.0f);
        visibility->variance[t][i] = k > 0 ? m * (1.0f - m) / k : 0.0f;
    }
}

/// The pixels an adaptive round adds samples to: those with `count` samples (all
/// earlier rounds added to them) whose error estimate max(s, c) / √count exceeds the
/// threshold, s the standard deviation of their samples' luminance and c how far their
/// mean departs from a straight line through the neighbours' means: the larger of
/// |2m − m_left − m_right| and |2m − m_up − m_down| (an edge's spread before its
/// samples show it; at the frame's border the one-sided difference). A smooth gradient
/// is no edge: there the centre's one sample is the filtered value to second order,
/// and the largest difference from a neighbour, which this replaced, spent samples on
/// it (classic at 640×360: 3.41 → 3.34 display RMS at 0.96 of the CPU time).
/// Reads the sums of the whole frame after the previous round: the same for any tiling.
std::vector<char> pixelsWantingSamples(const PixelSums& sums, int width, int height, int count,
                                 float threshold)
{
    std::vector<char> wanted(sums.size(), 0);
    auto mean = [&](std::size_t i) { return sums[i].lum / float(sums[i].count); };
    // The departure of m from the line through its neighbours a and b along one axis;
    // at the border (no b) the difference from the one neighbour.
    auto departure = [](float m, float a, bool hasA, float b, bool hasB) {
        if (hasA && hasB) return std::fabs(2 * m - a - b);
        return std::max(hasA ? std::fabs(m - a) : 0.0f, hasB ? std::fabs(m - b) : 0.0f);
    };
    tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y != rows.end(); ++y)
            for (int x = 0; x < width; ++x) {
                const std::size_t w = std::size_t(width), i = std::size_t(y) * w + std::size_t(x);
                const PixelSum& p = sums[i];
                if (p.count != count) continue;
                const float m = mean(i);
                float spread = 0;
                if (p.count > 1)
                    spread = std::sqrt(std::max(0.0f, (p.lum2 - float(p.count) * m * m) / float(p.count - 1)));
                const bool left = x > 0, right = x + 1 < width, up = y > 0, down = y + 1 < height;
                spread = std::max(spread, departure(m, left ? mean(i - 1) : 0.0f, left, right ? mean(i + 1) : 0.0f, right));
                spread = std::max(spread, departure(m, up ? mean(i - w) : 0.0f, up, down ? mean(i + w) : 0.0f, down));
                wanted[i] = spread / std::sqrt(float(p.count)) > threshold;
            }
    });
    return wanted;
}

} // namespace

std::ostream& operator<<(std::ostream& os, const RenderStats& s)
{
    return os << "RenderStats(wall " << s.wallSeconds << " s, setup " << s.setupSeconds
              << " s, traversal " << s.traversalSeconds << " s, march " << s.marchSeconds
              << " s, shade " << s.shadeSeconds << " s, primary " << s.primaryRays << ", shadow "
              << s.shadowRays << ", ao " << s.aoRays << ", hits " << s.hits << ", boxes "
              << s.boxes << ", box visits " << s.boxVisits << ", steps " << s.marchSteps << ')';
}

SceneCache::SceneCache() = default;
SceneCache::~SceneCache() = default;

void SceneCache::clear()
{
    // The scene goes, its bricks' memory stays for the next one: a sweep building a
    // scene per frame faults it in once.
    if (mScene) mBrickMemory = mScene->takeBrickMemory();
    mScene.reset();
}

const Accelerator& SceneCache::sceneFor(const fractal::Volume& volume)
{
    if (!mScene || !mScene->isOver(volume.surface, volume.iterations)) {
        clear(); // the old scene's memory first
        mScene = std::make_unique<Accelerator>(volume.surface, volume.iterations, std::move(mBrickMemory));
        ++mBuilds;
    }
    return *mScene;
}

Framebuffer renderFrame(const FrameParams& params, const fractal::Volume* volume,
                        const RenderOptions& options, RenderStats* stats)
{
    Framebuffer fb;
    renderFrameInto(fb, params, volume, options, stats);
    return fb;
}

namespace {

/// Throws ValueError for render settings no frame can be made with.
void checkRenderSettings(const RenderSettings& rs)
{
    if (rs.width <= 0 || rs.height <= 0)
        throw ValueError("render: image size must be positive, got " + std::to_string(rs.width) +
                         "x" + std::to_string(rs.height));
    if (rs.samples < 1)
        throw ValueError("render.samples: expected at least 1 sample per pixel, got " +
                         std::to_string(rs.samples));
    if (!rs.background.isFinite()) throw ValueError("render.background: expected finite values");

    if (!(rs.adaptiveThreshold >= 0) || !std::isfinite(rs.adaptiveThreshold))
        throw ValueError("render.adaptive_threshold: expected a finite value ≥ 0, got " +
                         std::to_string(rs.adaptiveThreshold));
    if (rs.adaptiveThreshold > 0 && rs.maxSamples < rs.samples)
        throw ValueError("render.max_samples: expected at least render.samples (" + std::to_string(rs.samples) +
                         "), got " + std::to_string(rs.maxSamples));
    if (!std::isfinite(rs.exposure) || std::fabs(rs.exposure) > 64)
        throw ValueError("render.exposure: expected stops in [-64, 64], got " + std::to_string(rs.exposure));
}

/// What a frame's rays are traced through: the volume's Embree scene (kept by the
/// scene cache, or owned), or the analytic estimate (direct mode).
struct FrameTracer {
    std::unique_ptr<Tracer> owned; ///< unless the scene cache keeps it
    const Tracer* tracer = nullptr;
    std::size_t boxes = 0;         ///< boxes of the Embree scene (0 in direct mode)

    FrameTracer(const FrameParams& params, const fractal::Volume* volume, const RenderOptions& options)
    {
        if (volume && !options.direct) {
            if (!volume->surface) throw ValueError("render: the volume has no surface grid");
            if (options.sceneCache) {
                const Accelerator& acc = options.sceneCache->sceneFor(*volume);
                boxes = acc.boxCount();
                tracer = &acc;
            } else {
                auto acc = std::make_unique<Accelerator>(volume->surface, volume->iterations);
                boxes = acc->boxCount();
                owned = std::move(acc);
            }
        } else {
            owned = std::make_unique<DirectTracer>(params.fractal, params.volume);
        }
        if (!tracer) tracer = owned.get();
    }
};

/// One frame's render, in its steps: set-up (tracer, refiner, tiles), the first
/// pass over every tile (a band at a time when streamed), the adaptive rounds, and
/// the stats. renderFrameInto and renderFrameBands run it.
class FrameRender {
public:
    FrameRender(Framebuffer& fb, const FrameParams& params, const fractal::Volume* volume,
                const RenderOptions& options, RenderStats* stats, int bandRows, const BandSink* sink)
        : mWall0(std::chrono::steady_clock::now()), mTsc0(__rdtsc()), mParams(checked(params)), mOptions(options),
          mStats(stats), mSink(sink), mFb(fb), mCamera(params.camera, params.render.width, params.render.height),
          mShader(withVolumeRanges(params, options.direct ? nullptr : volume)), // color.h
          mTracer(params, volume, options), mWallSetup(std::chrono::steady_clock::now())
    {
        const RenderSettings& rs = params.render;
        // Whole tile rows per band, so that a band's tiles are the frame's tiles.
        mRowsPerBand = sink ? std::max(kTileSize, (bandRows + kTileSize - 1) / kTileSize * kTileSize) : rs.height;
        fb.reshape(rs.width, std::min(mRowsPerBand, rs.height), Framebuffer::Uninitialised{}); // tiles write every value
        if (rs.refine && mTracer.boxes > 0) {
            VolumeParams vp = params.volume;
            vp.voxelSize = mTracer.tracer->voxelSize();
            mRefiner = std::make_unique<DirectTracer>(params.fractal, vp);
        }
        const bool adaptive = usesAdaptiveSampling(rs);
        if (adaptive) mSums = std::make_unique<PixelSums>(fb.pixelCount());
        if (rs.denoise) {
            if (sink) throw ValueError("renderFrameBands: the denoiser needs the whole frame (renderFrameInto)");
            mVisibility = std::make_unique<VisibilityPlanes>();
            mVisibility->reshape(rs.width, rs.height);
        }
        mTilesX = (rs.width + kTileSize - 1) / kTileSize;
        mTileCount = mTilesX * ((rs.height + kTileSize - 1) / kTileSize);
        // Adaptive rounds after the first pass: [m, min(2m, max_samples)) for m = n, 2n, …
        // Progress counts a tile once per pass (rounds included).
        if (adaptive)
            for (int m = rs.samples; m < rs.maxSamples; m *= 2) mRounds.emplace_back(m, std::min(2 * m, rs.maxSamples));
    }

    void run()
    {
        FrameJob job{mParams, mCamera, *mTracer.tracer, mRefiner.get(), mShader,
                     dynamic_cast<const Accelerator*>(mTracer.tracer), mFb, 0, isCameraInside(), mStats != nullptr,
                     mSums.get(), float(std::exp2(mParams.render.exposure)),
                     isOpaqueBackground(mParams.render), mVisibility.get()};
        firstPass(job);
        adaptiveRounds(job);
        if (mVisibility) {
            mSums.reset(); // the rounds are done: its memory goes before the denoiser's comes
            denoiseFrame(mFb, *mVisibility, float(mCamera.pixelAngle()), job.exposureScale);
        }
        if (mStats) collectStats();
    }

private:
    /// `params`, once its render settings are checked (before anything is built).
    static const FrameParams& checked(const FrameParams& params)
    {
        checkRenderSettings(params.render);
        return params;
    }

    /// Whether the camera sits inside the solid (it then sees the surface at 0).
    bool isCameraInside() const
    {
        std::unique_ptr<Tracer::Context> ctx(mTracer.tracer->newContext());
        return mTracer.tracer->isInside(*ctx, Vec3f(mCamera.position()));
    }

    /// Every tile once at render.samples, the frame whole or a band of rows at a
    /// time, each band handed to the sink before the next reuses its memory.
    void firstPass(FrameJob& job)
    {
        const RenderSettings& rs = mParams.render;
        if (!mSink) {
            tilePass(job, 0, mTileCount, -1);
            return;
        }
        for (int y0 = 0; y0 < rs.height; y0 += mRowsPerBand) {
            const int rows = std::min(mRowsPerBand, rs.height - y0);
            HAMILTON_CHECK(rows > 0 && y0 % kTileSize == 0);
            mFb.reshape(rs.width, rows, Framebuffer::Uninitialised{}); // keeps the memory
            job.firstPixel = std::uint64_t(y0) * std::uint64_t(rs.width);
            const int tileRow0 = y0 / kTileSize, tileRow1 = (y0 + rows + kTileSize - 1) / kTileSize;
            tilePass(job, tileRow0 * mTilesX, tileRow1 * mTilesX, -1);
            (*mSink)(mFb, y0);
        }
    }

    /// The adaptive rounds: each reads the whole frame's sums after the previous
    /// one, so which pixels get samples does not depend on tiles or threads.
    void adaptiveRounds(FrameJob& job)
    {
        const RenderSettings& rs = mParams.render;
        for (int round = 0; round < int(mRounds.size()); ++round) {
            mWanted = pixelsWantingSamples(*mSums, rs.width, rs.height, mRounds[std::size_t(round)].first,
                                           float(rs.adaptiveThreshold));
            const bool any = std::find(mWanted.begin(), mWanted.end(), char(1)) != mWanted.end();
            if (any) {
                tilePass(job, 0, mTileCount, round);
            } else if (mOptions.progress) {
                std::lock_guard<std::mutex> lock(mMutex);
                mTilesDone += mTileCount;
                reportProgress();
            }
        }
    }

    /// Tiles [tile0, tile1) in parallel: the first pass (`round` −1) or adaptive
    /// round `round`; each task sums its counters into the frame's.
    void tilePass(const FrameJob& job, int tile0, int tile1, int round)
    {
        const RenderSettings& rs = mParams.render;
        HAMILTON_CHECK(tile0 >= 0 && tile0 <= tile1 && tile1 <= mTileCount);
        tbb::parallel_for(tbb::blocked_range<int>(tile0, tile1, 1), [&](const tbb::blocked_range<int>& r) {
            // Embree wants flush-to-zero and denormals-are-zero on every thread.
            _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
            _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
            std::unique_ptr<Tracer::Context> ctx(mTracer.tracer->newContext());
            ctx->counters.timing = mStats != nullptr;
            TileStats ts;
            for (int tile = r.begin(); tile != r.end(); ++tile) {
                checkInterrupt(mOptions.interrupter); // a stop (Ctrl-C) ends the frame within a tile
                const int x0 = (tile % mTilesX) * kTileSize, y0 = (tile / mTilesX) * kTileSize;
                const int x1 = std::min(x0 + kTileSize, rs.width), y1 = std::min(y0 + kTileSize, rs.height);
                if (round < 0)
                    job.renderTile(*ctx, x0, y0, x1, y1, &ts);
                else
                    job.sampleTileMore(*ctx, x0, y0, x1, y1, mRounds[std::size_t(round)].first,
                                       mRounds[std::size_t(round)].second, mWanted, &ts);
                if (mOptions.progress) {
                    std::lock_guard<std::mutex> lock(mMutex);
                    ++mTilesDone;
                    reportProgress();
                }
            }
            std::lock_guard<std::mutex> lock(mMutex);
            mTotal.primaryRays += ts.primaryRays;
            mTotal.hits += ts.hits;
            mTotal.shade.shadowRays += ts.shade.shadowRays;
            mTotal.shade.aoRays += ts.shade.aoRays;
            mTotal.pixelCycles += ts.pixelCycles;
            mTraced.marchCycles += ctx->counters.marchCycles;
            mTraced.traceCycles += ctx->counters.traceCycles;
            mTraced.boxes += ctx->counters.boxes;
            mTraced.steps += ctx->counters.steps;
        });
    }

    /// RenderOptions::progress with the fraction of tiles done (mMutex held).
    void reportProgress() const
    {
        const int passes = 1 + int(mRounds.size());
        mOptions.progress(double(mTilesDone) / double(mTileCount * passes));
    }

    /// The frame's RenderStats: cycle counts to seconds at the measured clock rate.
    void collectStats() const
    {
        const auto wall1 = std::chrono::steady_clock::now();
        const double wall = std::chrono::duration<double>(wall1 - mWall0).count();
        const double cyclesPerSecond = double(__rdtsc() - mTsc0) / std::max(wall, 1e-9);
        RenderStats& stats = *mStats;
        stats = RenderStats{};
        stats.wallSeconds = wall;
        stats.setupSeconds = std::chrono::duration<double>(mWallSetup - mWall0).count();
        stats.marchSeconds = double(mTraced.marchCycles) / cyclesPerSecond;
        stats.traversalSeconds =
            double(mTraced.traceCycles - std::min(mTraced.traceCycles, mTraced.marchCycles)) / cyclesPerSecond;
        stats.shadeSeconds =
            double(mTotal.pixelCycles - std::min(mTotal.pixelCycles, mTraced.traceCycles)) / cyclesPerSecond;
        stats.primaryRays = mTotal.primaryRays;
        stats.shadowRays = mTotal.shade.shadowRays;
        stats.aoRays = mTotal.shade.aoRays;
        stats.hits = mTotal.hits;
        stats.boxes = mTracer.boxes;
        stats.boxVisits = mTraced.boxes;
        stats.marchSteps = mTraced.steps;
    }

    const std::chrono::steady_clock::time_point mWall0;
    const unsigned long long mTsc0;
    const FrameParams& mParams;
    const RenderOptions& mOptions;
    RenderStats* mStats;
    const BandSink* mSink; ///< null: the frame whole into mFb
    Framebuffer& mFb;
    const Camera mCamera;
    const Shader mShader;
    const FrameTracer mTracer;
    const std::chrono::steady_clock::time_point mWallSetup;
    int mRowsPerBand = 0;
    std::unique_ptr<DirectTracer> mRefiner; ///< refines volume hits on the analytic estimate (render.refine)
    std::unique_ptr<PixelSums> mSums;       ///< adaptive sampling's per-pixel sums
    std::unique_ptr<VisibilityPlanes> mVisibility; ///< render.denoise: the stochastic terms
    int mTilesX = 0, mTileCount = 0;
    std::vector<std::pair<int, int>> mRounds; ///< the adaptive rounds' sample ranges [m, m')
    std::vector<char> mWanted;              ///< the pixels the current adaptive round adds samples to

    std::mutex mMutex; ///< guards what the tasks sum and the progress
    int mTilesDone = 0;
    TileStats mTotal;
    TraceCounters mTraced;
};

} // namespace

void renderFrameInto(Framebuffer& fb, const FrameParams& params, const fractal::Volume* volume,
                     const RenderOptions& options, RenderStats* stats)
{
    FrameRender(fb, params, volume, options, stats, 0, nullptr).run();
}

void renderFrameBands(Framebuffer& band, int bandRows, const FrameParams& params, const fractal::Volume* volume,
                      const RenderOptions& options, const BandSink& sink, RenderStats* stats)
{
    if (usesAdaptiveSampling(params.render))
        throw ValueError("renderFrameBands: adaptive sampling needs the whole frame (renderFrameInto)");
    if (bandRows < 1) throw ValueError("renderFrameBands: expected a band of at least one row");
    FrameRender(band, params, volume, options, stats, bandRows, &sink).run();
}

bool isOpaqueBackground(const RenderSettings& rs)
{
    return rs.background.x != 0 || rs.background.y != 0 || rs.background.z != 0;
}

bool usesAdaptiveSampling(const RenderSettings& rs)
{
    return rs.adaptiveThreshold > 0 && rs.maxSamples > rs.samples;
}

std::size_t adaptivePixelBytes() { return sizeof(PixelSum); }

} // namespace hamilton::render
