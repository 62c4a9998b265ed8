// The accelerator's packets (rtcIntersect8, rtcOccluded8) against its single rays
// (rtcIntersect1, rtcOccluded1) on the classic set: the renderer traces primary and
// shadow rays in packets and promises the image of one ray at a time, so every
// answer must agree bitwise, full packets and partial ones alike.

#include "fractal/volume.h"
#include "render/accelerator.h"
#include "render/camera.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

namespace hamilton::render {
namespace {

constexpr double kVoxel = 3.0 / 128.0;

/// A unit vector from two uniform numbers (uniform on the sphere).
Vec3f unitVector(double u, double v)
{
    const double z = 2.0 * u - 1.0, r = std::sqrt(std::max(0.0, 1.0 - z * z)), phi = 2.0 * M_PI * v;
    return Vec3f(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
}

TEST(Accelerator, PacketsAnswerAsSingleRaysDo)
{
    openvdb::initialize();
    FractalParams fractal; // the classic set: lobes that shadow each other
    VolumeParams volume;
    volume.voxelSize = kVoxel;
    const fractal::Volume vol = fractal::buildVolume(fractal, volume);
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

TEST(Accelerator, CoherentPacketsAnswerAsSingleRaysDo)
{
    // Runs of 8 neighbouring pixels, as the renderer sends them: most boxes are
    // entered by all eight lanes, which march in one lockstep group (marchBox8 on
    // AVX2); every lane must end where the single ray does, bitwise, and so must the
    // shadow packets towards a point light from the hits.
    openvdb::initialize();
    FractalParams fractal;
    VolumeParams volume;
    volume.voxelSize = kVoxel;
    const fractal::Volume vol = fractal::buildVolume(fractal, volume);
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
