// The accelerator's packets (rtcIntersect8, rtcOccluded8) against its single rays
// (rtcIntersect1, rtcOccluded1) on the classic set: the renderer traces primary and
// shadow rays in packets and promises the image of one ray at a time, so every
// answer must agree bitwise, full packets and partial ones alike.

#include "classic_volume.h"
#include "fractal/volume.h"
#include "render/accelerator.h"
#include "render/camera.h"
#include "util/parallel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

namespace hamilton::render {
namespace {

using testing::classicVolume;
constexpr double kVoxel = testing::kClassicVoxel;

/// A unit vector from two uniform numbers (uniform on the sphere).
Vec3f unitVector(double u, double v)
{
    const double z = 2.0 * u - 1.0, r = std::sqrt(std::max(0.0, 1.0 - z * z)), phi = 2.0 * M_PI * v;
    return Vec3f(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
}

TEST(Accelerator, PacketsAnswerAsSingleRaysDo)
{
    const fractal::Volume& vol = classicVolume(); // lobes that shadow each other
    const Accelerator acc(vol.surface, vol.iterations);
    ASSERT_GT(acc.boxCount(), 0u);
    std::unique_ptr<Tracer::Context> ctx(acc.newContext());

    // Primary rays: from points on a sphere of radius 3 towards points within 1.4 of the origin.
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    const float far = std::numeric_limits<float>::infinity();
    std::vector<Hit> surfaceHits;
    int primaryHits = 0, primaryMisses = 0;
    for (int packet = 0; packet < 400; ++packet) {
        const int count = packet % 8 + 1; // partial packets too
        Ray rays[8];
        for (int i = 0; i < count; ++i) {
            const Vec3f from = unitVector(uniform(rng), uniform(rng)) * 3.0f;
            const Vec3f to = unitVector(uniform(rng), uniform(rng)) * float(1.4 * uniform(rng));
            rays[i] = Ray{from, normalize(to - from)};
        }
        Hit hits[8];
        bool found[8];
        acc.intersect8(*ctx, rays, count, far, hits, found);
        for (int i = 0; i < count; ++i) {
            Hit single;
            const bool hit = acc.intersect(*ctx, rays[i], 0.0f, far, &single);
            ASSERT_EQ(found[i], hit) << "packet " << packet << " lane " << i;
            if (!hit) {
                ++primaryMisses;
                continue;
            }
            ++primaryHits;
            EXPECT_EQ(hits[i].t, single.t);
            EXPECT_EQ(hits[i].position, single.position);
            EXPECT_EQ(hits[i].normal, single.normal);
            EXPECT_EQ(hits[i].iterations, single.iterations);
            surfaceHits.push_back(single);
        }
    }
    // Both outcomes occur, so the comparison above tested something.
    EXPECT_GT(primaryHits, 200);
    EXPECT_GT(primaryMisses, 200);

    // Shadow-like rays: from 2 voxels above each hit, towards random points far away
    // (point lights: finite tMax) or in random directions (infinite tMax).
    int occludedCount = 0, clearCount = 0;
    for (std::size_t first = 0; first < surfaceHits.size(); first += 8) {
        const int count = int(std::min<std::size_t>(8 - first / 8 % 8, surfaceHits.size() - first));
        Ray rays[8];
        float tMax[8];
        for (int i = 0; i < count; ++i) {
            const Hit& h = surfaceHits[first + std::size_t(i)];
            const Vec3f origin = h.position + h.normal * float(2.0 * kVoxel);
            Vec3f dir = unitVector(uniform(rng), uniform(rng));
            if (dot(dir, h.normal) < 0) dir = -dir; // above the surface, as a lit side
            rays[i] = Ray{origin, dir};
            tMax[i] = i % 2 ? far : float(4.0 * uniform(rng));
        }
        bool occluded[8];
        acc.occluded8(*ctx, rays, tMax, count, occluded);
        for (int i = 0; i < count; ++i) {
            const bool single = acc.isOccluded(*ctx, rays[i], 0.0f, tMax[i]);
            ASSERT_EQ(occluded[i], single) << "shadow ray " << first + std::size_t(i);
            (single ? occludedCount : clearCount)++;
        }
    }
    EXPECT_GT(occludedCount, 50);
    EXPECT_GT(clearCount, 50);
}

/// Rays from a point at distance 3 on `axis` towards points within 1.2 of the origin.
std::vector<Ray> raysFrom(const Vec3f& axis, int count, std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    std::vector<Ray> rays;
    for (int i = 0; i < count; ++i) {
        const Vec3f to = unitVector(uniform(rng), uniform(rng)) * float(1.2 * uniform(rng));
        rays.push_back(Ray{axis * 3.0f, normalize(to - axis * 3.0f)});
    }
    return rays;
}

/// The hits (or misses) of `rays`, in packets of eight, and one shadow-like ray per hit.
struct Traced {
    std::vector<Hit> hits;
    std::vector<char> found, occluded;
};
Traced trace(const Accelerator& acc, const std::vector<Ray>& rays, std::size_t first, std::size_t end)
{
    std::unique_ptr<Tracer::Context> ctx(acc.newContext());
    Traced out;
    for (std::size_t p = first; p < end; p += 8) {
        const int count = int(std::min<std::size_t>(8, end - p));
        Hit hits[8];
        bool found[8];
        acc.intersect8(*ctx, &rays[p], count, std::numeric_limits<float>::infinity(), hits, found);
        for (int i = 0; i < count; ++i) {
            out.hits.push_back(hits[i]);
            out.found.push_back(found[i]);
            const Ray up{hits[i].position + hits[i].normal * float(2.0 * kVoxel), Vec3f(0.0f, 1.0f, 0.0f)};
            out.occluded.push_back(found[i] && acc.isOccluded(*ctx, up, 0.0f, 4.0f));
        }
    }
    return out;
}

TEST(Accelerator, BricksAreFilledWhenFirstEnteredAndAnswerTheSameInAnyOrder)
{
    // A box's brick is filled the first time a ray enters it, into the next free
    // slot (render/brick.h): rays that see one side of the set fill part of the
    // boxes, and the answers must not depend on which boxes were filled before, in
    // which order, or by which of several threads racing to fill the same box (the
    // threads of this machine).
    const fractal::Volume& vol = classicVolume();
    const std::vector<Ray> front = raysFrom(Vec3f(0.0f, 0.0f, -1.0f), 4000, 7);
    const std::vector<Ray> side = raysFrom(Vec3f(1.0f, 0.0f, 0.0f), 4000, 8);

    const Accelerator first(vol.surface, vol.iterations);
    EXPECT_EQ(first.filledBoxCount(), 0u); // nothing before a ray enters
    const Traced reference = trace(first, front, 0, front.size());
    const std::size_t filled = first.filledBoxCount();
    EXPECT_GT(filled, first.boxCount() / 10);
    EXPECT_LT(filled, first.boxCount()); // the front rays and their shadow rays see part of the set

    // The same rays after the side's have filled other boxes first...
    const Accelerator after(vol.surface, vol.iterations);
    trace(after, side, 0, side.size());
    const std::size_t bySide = after.filledBoxCount();
    const Traced second = trace(after, front, 0, front.size());
    EXPECT_GT(after.filledBoxCount(), bySide); // the front filled boxes of its own
    // ...and on every core at once, in slices of 64 rays, racing for the boxes.
    const Accelerator raced(vol.surface, vol.iterations);
    std::vector<Traced> slices((front.size() + 63) / 64);
    tbb::parallel_for(std::size_t(0), slices.size(), [&](std::size_t k) {
        slices[k] = trace(raced, front, 64 * k, std::min(front.size(), 64 * k + 64));
    });
    EXPECT_EQ(raced.filledBoxCount(), filled); // each box filled once, the same boxes

    int hits = 0;
    for (std::size_t i = 0; i < front.size(); ++i) {
        const Traced& r = slices[i / 64];
        const std::size_t j = i % 64;
        ASSERT_EQ(second.found[i], reference.found[i]) << i;
        ASSERT_EQ(r.found[j], reference.found[i]) << i;
        ASSERT_EQ(second.occluded[i], reference.occluded[i]) << i;
        ASSERT_EQ(r.occluded[j], reference.occluded[i]) << i;
        if (!reference.found[i]) continue;
        ++hits;
        for (const Hit* h : {&second.hits[i], &r.hits[j]}) {
            EXPECT_EQ(h->t, reference.hits[i].t) << i;
            EXPECT_EQ(h->position, reference.hits[i].position) << i;
            EXPECT_EQ(h->normal, reference.hits[i].normal) << i;
            EXPECT_EQ(h->iterations, reference.hits[i].iterations) << i;
        }
    }
    EXPECT_GT(hits, 1000);
}

TEST(Accelerator, CoherentPacketsAnswerAsSingleRaysDo)
{
    // Runs of 8 neighbouring pixels, as the renderer sends them: most boxes are
    // entered by all eight lanes, which march in one lockstep group (marchLaneGroup:
    // eight lanes on AVX2); every lane must end where the single ray does, bitwise,
    // and so must the shadow packets towards a point light from the hits.
    const fractal::Volume& vol = classicVolume();
    const Accelerator acc(vol.surface, vol.iterations);
    std::unique_ptr<Tracer::Context> ctx(acc.newContext());
    CameraParams cam; // the classic still's view
    const int width = 320, height = 180;
    const Camera camera(cam, width, height);
    const float far = std::numeric_limits<float>::infinity();
    const Vec3f light(3.0f, 4.0f, -5.0f);
    int hitLanes = 0, fullRuns = 0, shadowed = 0, lit = 0;
    for (int y = 0; y < height; y += 3)
        for (int x0 = 0; x0 < width; x0 += 8) {
            Ray rays[8];
            for (int i = 0; i < 8; ++i) rays[i] = camera.ray(x0 + i + 0.5, y + 0.5);
            Hit hits[8];
            bool found[8];
            acc.intersect8(*ctx, rays, 8, far, hits, found);
            Ray shadows[8];
            float tMax[8];
            int lane[8], m = 0;
            for (int i = 0; i < 8; ++i) {
                Hit single;
                ASSERT_EQ(found[i], acc.intersect(*ctx, rays[i], 0.0f, far, &single)) << x0 + i << "," << y;
                if (!found[i]) continue;
                ++hitLanes;
                EXPECT_EQ(hits[i].t, single.t) << x0 + i << "," << y;
                EXPECT_EQ(hits[i].normal, single.normal) << x0 + i << "," << y;
                const Vec3f origin = hits[i].position + hits[i].normal * float(2.0 * kVoxel);
                shadows[m] = Ray{origin, normalize(light - origin)};
                tMax[m] = length(light - origin);
                lane[m++] = i;
            }
            fullRuns += std::all_of(found, found + 8, [](bool f) { return f; });
            bool occluded[8];
            acc.occluded8(*ctx, shadows, tMax, m, occluded);
            for (int j = 0; j < m; ++j) {
                const bool single = acc.isOccluded(*ctx, shadows[j], 0.0f, tMax[j]);
                ASSERT_EQ(occluded[j], single) << "shadow of lane " << lane[j];
                (single ? shadowed : lit)++;
            }
        }
    EXPECT_GT(hitLanes, 5000);
    EXPECT_GT(fullRuns, 400); // runs whose eight lanes all hit
    EXPECT_GT(shadowed, 500);
    EXPECT_GT(lit, 500);
}

} // namespace
} // namespace hamilton::render
