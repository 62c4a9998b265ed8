#include "render/renderer.h"

#include "util/error.h"
#include "util/parallel.h"
#include "fractal/volume.h"
#include "render/accelerator.h"
#include "render/camera.h"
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
#include <vector>

namespace hamilton::render {

namespace {

constexpr int kTileSize = 16; ///< pixels

/// Per-tile sums merged into RenderStats.
struct TileStats {
    std::size_t primaryRays = 0, hits = 0;
    ShadeCounters shade;
    unsigned long long pixelCycles = 0;
};

struct FrameJob {
    const FrameParams& params;
    const Camera& camera;
    const Tracer& tracer;
    const DirectTracer* refiner; ///< non-null: refine volume hits with the analytic estimate
    const Shader& shader;
    const Accelerator* packets; ///< non-null: primary rays go to it in packets of 8
    Framebuffer& fb;
    bool cameraInside;
    bool timing;

    void renderTile(Tracer::Context& ctx, int x0, int y0, int x1, int y1, TileStats* ts) const;
};

void FrameJob::renderTile(Tracer::Context& ctx, int x0, int y0, int x1, int y1, TileStats* ts) const
{
    const int n = params.render.samples;
    const float invN = 1.0f / float(n);
    const Vec3f background(params.render.background);
    const float far = std::numeric_limits<float>::infinity();
    constexpr int kRun = 8; ///< pixels of a row whose primary rays share packets
    const bool usePackets = packets && !cameraInside;
    std::vector<Ray> runRays(usePackets ? std::size_t(kRun * n) : 0);
    std::vector<Hit> runHits(runRays.size());
    std::vector<char> runFound(runRays.size());
    // Shadow answers of the run's hits, traced in packets of 8 (one per light and
    // sample) for the first kPacketLights lights; −1: the shader traces it itself.
    constexpr std::size_t kPacketLights = 4;
    const std::size_t lights = shader.lightCount();
    const std::size_t packetLights = std::min(lights, kPacketLights);
    std::vector<signed char> runShadowed(runRays.size() * lights, -1);
    const auto packetHit = [&](std::size_t slot, Hit* hit) {
        if (!runFound[slot]) return false;
        *hit = runHits[slot];
        return true;
    };
    const auto primaryRay = [&](int x, int y, std::uint64_t pixel, int k) {
        float dx, dy;
        stratifiedOffset(k, n, random01(params.frame, pixel, k, 0), random01(params.frame, pixel, k, 1), &dx, &dy);
        return camera.ray(double(x) + dx, double(y) + dy);
    };
    for (int y = y0; y < y1; ++y)
        for (int xr = x0; xr < x1; xr += kRun) {
            const int xEnd = std::min(xr + kRun, x1), count = xEnd - xr;
            const unsigned long long cRun = timing && usePackets ? __rdtsc() : 0;
            if (usePackets) {
                // The run's primary rays, sample by sample, one packet each: the same
                // hits as one ray at a time (Accelerator::intersect8).
                Ray rays[kRun];
                Hit hits8[kRun];
                bool found8[kRun];
                for (int k = 0; k < n; ++k) {
                    for (int i = 0; i < count; ++i) rays[i] = primaryRay(xr + i, y, fb.index(xr + i, y), k);
                    packets->intersect8(ctx, rays, count, far, hits8, found8);
                    for (int i = 0; i < count; ++i) {
                        // Refinement here, before the shadow rays leave the hit.
                        if (found8[i] && refiner) refiner->refine(rays[i], 2.0 * tracer.voxelSize(), &hits8[i]);
                        runRays[std::size_t(i * n + k)] = rays[i];
                        runHits[std::size_t(i * n + k)] = hits8[i];
                        runFound[std::size_t(i * n + k)] = found8[i];
                    }
                    for (std::size_t li = 0; li < packetLights; ++li) {
                        Ray shadowRays[kRun];
                        float shadowMax[kRun];
                        int lane[kRun];
                        int m = 0;
                        for (int i = 0; i < count; ++i) {
                            const std::size_t slot = std::size_t(i * n + k);
                            runShadowed[slot * lights + li] = -1;
                            if (found8[i] &&
                                shader.shadowRay(hits8[i], li, tracer.voxelSize(), &shadowRays[m], &shadowMax[m]))
                                lane[m++] = i;
                        }
                        if (m == 0) continue;
                        bool occluded[kRun];
                        packets->occluded8(ctx, shadowRays, shadowMax, m, occluded);
                        ts->shade.shadowRays += std::size_t(m);
                        for (int j = 0; j < m; ++j)
                            runShadowed[std::size_t(lane[j] * n + k) * lights + li] = occluded[j] ? 1 : 0;
                    }
                }
            }
            for (int x = xr; x < xEnd; ++x) {
                const unsigned long long c0 = timing && !usePackets ? __rdtsc() : 0;
                const std::uint64_t pixel = fb.index(x, y);
                Vec3f rgb, normal, position, albedo;
                float iterations = 0, zMin = kFarDepth;
                int hits = 0;
                for (int k = 0; k < n; ++k) {
                    const std::size_t slot = std::size_t((x - xr) * n + k);
                    const Ray ray = usePackets ? runRays[slot] : primaryRay(x, y, pixel, k);
                    Hit hit;
                    ShadeResult shaded;
                    if (cameraInside) {
                        // The camera is embedded in the solid: the surface is at the lens,
                        // unlit (no light reaches the inside).
                        hit.t = 0;
                        hit.position = ray.origin;
                        hit.normal = -ray.direction;
                        shaded.albedo = shader.albedoAt(0.0f);
                        shaded.color = shaded.albedo * float(params.material.ambient);
                    } else if (usePackets) {
                        if (!packetHit(slot, &hit)) {
                            rgb += background;
                            continue;
                        }
                        // Refined and shadow-tested above, in the packet.
                        shaded = shader.shade(hit, ray, tracer, ctx, pixel, k, &ts->shade,
                                              runShadowed.data() + slot * lights);
                    } else if (tracer.intersect(ctx, ray, 0.0f, far, &hit)) {
                        // Refinement: the analytic root within 2 voxels of the volume's.
                        if (refiner) refiner->refine(ray, 2.0 * tracer.voxelSize(), &hit);
                        shaded = shader.shade(hit, ray, tracer, ctx, pixel, k, &ts->shade);
                    } else {
                        rgb += background;
                        continue;
                    }
                    ++hits;
                    rgb += shaded.color;
                    albedo += shaded.albedo;
                    normal += hit.normal;
                    position += hit.position;
                    iterations += hit.iterations;
                    zMin = std::min(zMin, hit.t);
                }
                ts->primaryRays += std::size_t(n);
                ts->hits += std::size_t(hits);
                const std::size_t i = pixel;
                fb.plane(Channel::R)[i] = rgb.x * invN;
                fb.plane(Channel::G)[i] = rgb.y * invN;
                fb.plane(Channel::B)[i] = rgb.z * invN;
                fb.plane(Channel::A)[i] = float(hits) * invN;
                if (hits > 0) {
                    const float invH = 1.0f / float(hits);
                    const float nl = length(normal);
                    const Vec3f nn = nl > 0 ? normal / nl : Vec3f(0, 0, 0);
                    fb.plane(Channel::Z)[i] = zMin;
                    fb.plane(Channel::NX)[i] = nn.x;
                    fb.plane(Channel::NY)[i] = nn.y;
                    fb.plane(Channel::NZ)[i] = nn.z;
                    fb.plane(Channel::PX)[i] = position.x * invH;
                    fb.plane(Channel::PY)[i] = position.y * invH;
                    fb.plane(Channel::PZ)[i] = position.z * invH;
                    fb.plane(Channel::AlbedoR)[i] = albedo.x * invH;
                    fb.plane(Channel::AlbedoG)[i] = albedo.y * invH;
                    fb.plane(Channel::AlbedoB)[i] = albedo.z * invH;
                    fb.plane(Channel::Iterations)[i] = iterations * invH;
                } else {
                    fb.plane(Channel::Z)[i] = kFarDepth;
                    for (int c = int(Channel::NX); c < kChannelCount; ++c) fb.planes[c][i] = 0.0f;
                }
                if (timing && !usePackets) ts->pixelCycles += __rdtsc() - c0;
            }
            if (timing && usePackets) ts->pixelCycles += __rdtsc() - cRun;
        }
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

void SceneCache::clear() { mScene.reset(); }

const Accelerator& SceneCache::sceneFor(const fractal::Volume& volume)
{
    if (!mScene || !mScene->isOver(volume.surface, volume.iterations)) {
        mScene.reset(); // the old scene's memory first
        mScene = std::make_unique<Accelerator>(volume.surface, volume.iterations);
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

void renderFrameInto(Framebuffer& fb, const FrameParams& params, const fractal::Volume* volume,
                     const RenderOptions& options, RenderStats* stats)
{
    const auto wall0 = std::chrono::steady_clock::now();
    const unsigned long long tsc0 = __rdtsc();
    const RenderSettings& rs = params.render;
    if (rs.width <= 0 || rs.height <= 0)
        throw ValueError("render: image size must be positive, got " + std::to_string(rs.width) +
                         "x" + std::to_string(rs.height));
    if (rs.samples < 1)
        throw ValueError("render.samples: expected at least 1 sample per pixel, got " +
                         std::to_string(rs.samples));
    if (!rs.background.isFinite()) throw ValueError("render.background: expected finite values");

    const Camera camera(params.camera, rs.width, rs.height);
    const Shader shader(params);

    std::unique_ptr<Tracer> ownTracer; // unless the scene cache keeps it
    const Tracer* tracer = nullptr;
    std::size_t boxes = 0;
    if (volume && !options.direct) {
        if (!volume->surface) throw ValueError("render: the volume has no surface grid");
        if (options.sceneCache) {
            const Accelerator& acc = options.sceneCache->sceneFor(*volume);
            boxes = acc.boxCount();
            tracer = &acc;
        } else {
            auto acc = std::make_unique<Accelerator>(volume->surface, volume->iterations);
            boxes = acc->boxCount();
            ownTracer = std::move(acc);
        }
    } else {
        ownTracer = std::make_unique<DirectTracer>(params.fractal, params.volume);
    }
    if (!tracer) tracer = ownTracer.get();
    const auto wallSetup = std::chrono::steady_clock::now();

    bool inside;
    {
        std::unique_ptr<Tracer::Context> ctx(tracer->newContext());
        inside = tracer->isInside(*ctx, Vec3f(camera.position()));
    }

    fb.reshape(rs.width, rs.height, Framebuffer::Uninitialised{}); // tiles write every value
    std::unique_ptr<DirectTracer> refiner;
    if (rs.refine && boxes > 0) {
        VolumeParams vp = params.volume;
        vp.voxelSize = tracer->voxelSize();
        refiner = std::make_unique<DirectTracer>(params.fractal, vp);
    }
    const auto* packets = dynamic_cast<const Accelerator*>(tracer);
    const FrameJob job{params, camera, *tracer, refiner.get(), shader, packets, fb, inside, stats != nullptr};
    const int tilesX = (rs.width + kTileSize - 1) / kTileSize;
    const int tilesY = (rs.height + kTileSize - 1) / kTileSize;
    const int tileCount = tilesX * tilesY;

    std::mutex mutex;
    int tilesDone = 0;
    TileStats total;
    TraceCounters traced;
    tbb::parallel_for(tbb::blocked_range<int>(0, tileCount, 1), [&](const tbb::blocked_range<int>& r) {
        // Embree wants flush-to-zero and denormals-are-zero on every thread.
        _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
        _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
        std::unique_ptr<Tracer::Context> ctx(tracer->newContext());
        ctx->counters.timing = stats != nullptr;
        TileStats ts;
        for (int tile = r.begin(); tile != r.end(); ++tile) {
            const int x0 = (tile % tilesX) * kTileSize, y0 = (tile / tilesX) * kTileSize;
            job.renderTile(*ctx, x0, y0, std::min(x0 + kTileSize, rs.width),
                           std::min(y0 + kTileSize, rs.height), &ts);
            if (options.progress) {
                std::lock_guard<std::mutex> lock(mutex);
                ++tilesDone;
                options.progress(double(tilesDone) / double(tileCount));
            }
        }
        std::lock_guard<std::mutex> lock(mutex);
        total.primaryRays += ts.primaryRays;
        total.hits += ts.hits;
        total.shade.shadowRays += ts.shade.shadowRays;
        total.shade.aoRays += ts.shade.aoRays;
        total.pixelCycles += ts.pixelCycles;
        traced.marchCycles += ctx->counters.marchCycles;
        traced.traceCycles += ctx->counters.traceCycles;
        traced.boxes += ctx->counters.boxes;
        traced.steps += ctx->counters.steps;
    });

    if (stats) {
        const auto wall1 = std::chrono::steady_clock::now();
        const double wall = std::chrono::duration<double>(wall1 - wall0).count();
        const double cyclesPerSecond = double(__rdtsc() - tsc0) / std::max(wall, 1e-9);
        *stats = RenderStats{};
        stats->wallSeconds = wall;
        stats->setupSeconds = std::chrono::duration<double>(wallSetup - wall0).count();
        stats->marchSeconds = double(traced.marchCycles) / cyclesPerSecond;
        stats->traversalSeconds =
            double(traced.traceCycles - std::min(traced.traceCycles, traced.marchCycles)) / cyclesPerSecond;
        stats->shadeSeconds =
            double(total.pixelCycles - std::min(total.pixelCycles, traced.traceCycles)) / cyclesPerSecond;
        stats->primaryRays = total.primaryRays;
        stats->shadowRays = total.shade.shadowRays;
        stats->aoRays = total.shade.aoRays;
        stats->hits = total.hits;
        stats->boxes = boxes;
        stats->boxVisits = traced.boxes;
        stats->marchSteps = traced.steps;
    }
}

} // namespace hamilton::render
