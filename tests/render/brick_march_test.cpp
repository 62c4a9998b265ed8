// The brick march (brick_march_lanes.h) is written once and run at 1, 4 and 8 lanes
// (8 where the CPU has AVX2). Its promise: every lane's hit is the one-lane march's,
// bitwise, whatever the width and whatever the other lanes do. Checked here on the
// bricks of the classic set against a reference written independently in this file:
// the sphere trace of marcher.h, one ray and one float at a time, on the brick's own
// trilinear field and the 64-bit skip masks, set up by the ray's own clip to the box
// (the scalar march as it was before the march was written over lanes; the packets'
// set-up is the lane march's too now), for coherent groups (most of the eight lanes in one
// box) and scattered ones, nearest hits and any hits.

#include "classic_volume.h"
#include "fractal/volume.h"
#include "render/brick_march.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <utility>
#include <cmath>
#include <random>
#include <vector>

namespace hamilton::render::detail {
namespace {

using testing::classicVolume;

/// The brick's trilinear value at brick-local (x, y, z): the cell min(int(q), 7) per
/// axis, its eight values blended z, then y, then x.
float referenceSample(const float* b, float x, float y, float z)
{
    const int i = std::min(int(x), kBrickCells - 1), j = std::min(int(y), kBrickCells - 1),
              k = std::min(int(z), kBrickCells - 1);
    const float u = x - float(i), v = y - float(j), w = z - float(k);
    const auto at = [&](int di, int dj, int dk) { return b[((i + di) * kBrickDim + j + dj) * kBrickDim + k + dk]; };
    const float c00 = at(0, 0, 0) + w * (at(0, 0, 1) - at(0, 0, 0));
    const float c01 = at(0, 1, 0) + w * (at(0, 1, 1) - at(0, 1, 0));
    const float c10 = at(1, 0, 0) + w * (at(1, 0, 1) - at(1, 0, 0));
    const float c11 = at(1, 1, 0) + w * (at(1, 1, 1) - at(1, 1, 0));
    const float c0 = c00 + v * (c01 - c00), c1 = c10 + v * (c11 - c10);
    return c0 + u * (c1 - c0);
}

/// One ray through one box, one float at a time: t ← min(t + max(κ s, ½ voxel, skip), t1)
/// with the skip of the largest mask level whose bit of the current cell is clear.
struct ReferenceResult {
    bool entered = false, hit = false;
    float t = 0.0f;
    unsigned steps = 0;
};
ReferenceResult referenceMarch(const BrickSet& bricks, const Marcher& marcher, unsigned primID, const Lane& lane,
                               bool anyHit)
{
    ReferenceResult r;
    // The ray in the box's index space, and its clip to the box's slabs.
    const Box& box = bricks.boxes[primID];
    const Vec3f index = marcher.indexFromWorld(Vec3f(lane.org[0], lane.org[1], lane.org[2]));
    const float inv = 1.0f / marcher.voxelSize();
    const Vec3f o = index - Vec3f(box.origin[0], box.origin[1], box.origin[2]);
    const Vec3f d(lane.dir.x * inv, lane.dir.y * inv, lane.dir.z * inv);
    const float invMaxDir = 1.0f / std::max(std::fabs(d.x), std::max(std::fabs(d.y), std::fabs(d.z)));
    const float invDir[3] = {1.0f / lane.dir.x, 1.0f / lane.dir.y, 1.0f / lane.dir.z};
    float t = lane.tnear, t1 = lane.tfar;
    for (int a = 0; a < 3; ++a) {
        float ta = (box.lo[a] - lane.org[a]) * invDir[a], tb = (box.hi[a] - lane.org[a]) * invDir[a];
        if (ta > tb) std::swap(ta, tb);
        t = std::max(t, ta);
        t1 = std::min(t1, tb);
    }
    if (!(t <= t1)) return r;
    r.entered = true;
    const float* b = bricks.brick(box);
    const SkipMasks& masks = bricks.skipMasks[primID];
    const float voxel = marcher.voxelSize();
    const auto f = [&](float q) { return referenceSample(b, o.x + d.x * q, o.y + d.y * q, o.z + d.z * q); };
    const auto skip = [&](float q) {
        const int i = std::min(int(o.x + d.x * q), kBrickCells - 1), j = std::min(int(o.y + d.y * q), kBrickCells - 1),
                  k = std::min(int(o.z + d.z * q), kBrickCells - 1);
        for (int m = kSkipLevels - 1; m >= 0; --m)
            if (!((masks.near[m][i] >> (8 * j + k)) & 1u)) return (float(kSkipCells[m]) - 1e-3f) * invMaxDir;
        return 0.0f;
    };
    float s = f(t);
    r.steps = 1;
    if (s <= 0.0f) {
        r.hit = true;
        r.t = t;
        return r;
    }
    while (t < t1) {
        const float tn = std::min(t + std::max(std::max(march::kSafety * s, march::kMinStep * voxel), skip(t)), t1);
        const float sn = f(tn);
        ++r.steps;
        if (sn <= 0.0f) {
            r.hit = true;
            r.t = anyHit ? tn : march::findRoot(f, t, s, tn, sn, voxel);
            return r;
        }
        t = tn;
        s = sn;
    }
    return r;
}

/// A unit vector from two uniform numbers (uniform on the sphere).
Vec3f unitVector(double u, double v)
{
    const double z = 2.0 * u - 1.0, r = std::sqrt(std::max(0.0, 1.0 - z * z)), phi = 2.0 * M_PI * v;
    return Vec3f(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
}

TEST(BrickMarch, EveryWidthAnswersAsTheReferenceDoes)
{
    const fractal::Volume& vol = classicVolume();
    const Marcher marcher(*vol.surface);
    const BrickSet bricks = buildBricks(*vol.surface, vol.iterations.get());
    ASSERT_GT(bricks.boxes.size(), 100u);
    Marcher::Accessor acc = marcher.accessor(), iterAcc(vol.iterations->tree());
    std::vector<int> widths = {1, 4};
    if (marchWidth() == 8) widths.push_back(8);

    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    int hits = 0, misses = 0, wideGroups = 0, comparisons = 0;
    for (int group = 0; group < 600; ++group) {
        // Coherent groups (a spread of 0.02 rad: neighbouring pixels) and scattered ones.
        const bool coherent = group % 2 == 0;
        const int count = group % 8 + 1;
        const Vec3f from = unitVector(uniform(rng), uniform(rng)) * 2.5f;
        const Vec3f centre = unitVector(uniform(rng), uniform(rng)) * float(0.8 * uniform(rng));
        Lane lanes[8];
        for (int l = 0; l < count; ++l) {
            const Vec3f to = coherent ? centre + unitVector(uniform(rng), uniform(rng)) * 0.05f
                                      : unitVector(uniform(rng), uniform(rng)) * float(1.2 * uniform(rng));
            const Vec3f dir = normalize(to - from);
            lanes[l] = Lane{{from.x, from.y, from.z}, dir, 0.0f, l % 3 == 2 ? 2.0f : 1e30f};
        }
        const bool anyHit = group % 4 >= 2;
        for (unsigned primID = 0; primID < bricks.boxes.size(); ++primID) {
            ReferenceResult ref[8];
            int entered = 0;
            bricks.prepare(primID, acc, &iterAcc); // filled before the reference reads it
            for (int l = 0; l < count; ++l) {
                ref[l] = referenceMarch(bricks, marcher, primID, lanes[l], anyHit);
                entered += ref[l].entered;
            }
            if (entered == 0) continue;
            wideGroups += entered > 4;
            unsigned steps = 0;
            for (int l = 0; l < count; ++l) steps += ref[l].steps;
            for (const int width : widths) {
                TraceCounters counters;
                bool hit[8];
                float t[8];
                marchLaneGroup(bricks, marcher, primID, lanes, count, anyHit, width, counters, hit, t);
                for (int l = 0; l < count; ++l) {
                    ASSERT_EQ(hit[l], ref[l].hit) << "width " << width << " box " << primID << " lane " << l;
                    if (hit[l]) {
                        ASSERT_EQ(t[l], ref[l].t) << "width " << width << " box " << primID << " lane " << l;
                    }
                }
                EXPECT_EQ(counters.steps, steps) << "width " << width << " box " << primID;
                EXPECT_EQ(counters.boxes, unsigned(entered)) << "width " << width;
                ++comparisons;
            }
            // The single-ray entry (the ray's form set once, as rtcIntersect1 does).
            for (int l = 0; l < count; ++l) {
                if (!ref[l].entered) continue;
                const RayForm form = rayForm(marcher, Vec3f(lanes[l].org[0], lanes[l].org[1], lanes[l].org[2]),
                                             lanes[l].dir);
                TraceCounters counters;
                float t = -1.0f;
                const bool hit = marchBox(bricks, primID, form, lanes[l].org, lanes[l].tnear, lanes[l].tfar,
                                          marcher.voxelSize(), anyHit, counters, &t);
                ASSERT_EQ(hit, ref[l].hit) << "single ray, box " << primID << " lane " << l;
                if (hit) {
                    ASSERT_EQ(t, ref[l].t) << "single ray, box " << primID << " lane " << l;
                }
                EXPECT_EQ(counters.steps, ref[l].steps);
                (hit ? hits : misses)++;
            }
        }
    }
    // Both outcomes, many comparisons, and groups wider than four lanes in one box.
    EXPECT_GT(hits, 500);
    EXPECT_GT(misses, 500);
    EXPECT_GT(wideGroups, 200);
    EXPECT_GT(comparisons, 5000);
}

} // namespace
} // namespace hamilton::render::detail
