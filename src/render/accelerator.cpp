#include "render/accelerator.h"

#include "util/error.h"
#include "util/parallel.h"
#include "util/memory.h"

#include <embree3/rtcore.h>
#include <x86intrin.h>

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace hamilton::render {

namespace {

/// A brick: the (8 + 1)³ voxel values from a leaf's origin to the next leaf's first
/// voxels, so the trilinear field over the leaf's 8³ cells needs no tree look-ups.
constexpr int kBrickCells = 8;                 ///< cells per axis (one leaf)
constexpr int kBrickDim = kBrickCells + 1;     ///< values per axis
constexpr int kBrickValues = kBrickDim * kBrickDim * kBrickDim;

/// One box of the scene: the cells of one brick, in world bounds (float), with the
/// index-space position of its first value and its values' offset in `bricks`.
struct Box {
    float lo[3];
    float hi[3];
    float origin[3];
    std::uint32_t offset;
};

/// Trilinear interpolation inside a brick at brick-local index coordinates in
/// [0, 8]³. The marcher only asks for points of the ray clipped to the box, so up to
/// rounding (a coordinate of −1e-6 or 8 + 1e-6: truncation and the min keep the cell
/// in range, and the weight is off by the same 1e-6).
__attribute__((always_inline)) inline float brickSample(const float* b, float x, float y, float z)
{
    const int i = std::min(int(x), kBrickCells - 1), j = std::min(int(y), kBrickCells - 1),
              k = std::min(int(z), kBrickCells - 1);
    const float u = x - float(i), v = y - float(j), w = z - float(k);
    const float* c = b + (i * kBrickDim + j) * kBrickDim + k;
    constexpr int sx = kBrickDim * kBrickDim, sy = kBrickDim;
    const float c00 = c[0] + w * (c[1] - c[0]);
    const float c01 = c[sy] + w * (c[sy + 1] - c[sy]);
    const float c10 = c[sx] + w * (c[sx + 1] - c[sx]);
    const float c11 = c[sx + sy] + w * (c[sx + sy + 1] - c[sx + sy]);
    const float c0 = c00 + v * (c01 - c00);
    const float c1 = c10 + v * (c11 - c10);
    return c0 + u * (c1 - c0);
}

/// Empty-space masks of a brick: 8³ bits (word i = cell row x, bit 8·y + z), one per
/// skip distance. A cell is "solid" when one of its 8 corner values is ≤ 0 (only such
/// cells can hold a point with s ≤ 0: trilinear values are convex combinations of the
/// corners). near[m] holds the cells within chessboard distance kSkipCells[m] of a
/// solid cell (the solid set dilated by that many 3³ cubes); from a point in a cell
/// outside near[m], every point within kSkipCells[m] cells (max norm) is outside any
/// solid cell, so the march may step that far (clipped to the box) without sampling.
constexpr int kSkipLevels = 3;
constexpr int kSkipCells[kSkipLevels] = {1, 2, 4};
struct SkipMasks {
    std::uint64_t near[kSkipLevels][kBrickCells];
};

/// One 3³-cube dilation of an 8³ mask.
inline void dilate(std::uint64_t m[kBrickCells])
{
    std::uint64_t r[kBrickCells];
    for (int i = 0; i < kBrickCells; ++i) {
        std::uint64_t w = m[i];
        w |= ((w << 1) & 0xFEFEFEFEFEFEFEFEull) | ((w >> 1) & 0x7F7F7F7F7F7F7F7Full); // z
        w |= (w << 8) | (w >> 8);                                                     // y
        r[i] = w;
    }
    for (int i = 0; i < kBrickCells; ++i)                                             // x
        m[i] = r[i] | (i > 0 ? r[i - 1] : 0) | (i + 1 < kBrickCells ? r[i + 1] : 0);
}

/// The masks of a brick from its values' signs: `neg[i * 9 + j]` has bit k set when
/// value (i, j, k) ≤ 0.
inline void buildSkipMasks(const std::uint16_t* neg, SkipMasks* out)
{
    std::uint64_t m[kBrickCells];
    for (int i = 0; i < kBrickCells; ++i) {
        std::uint64_t w = 0;
        for (int j = 0; j < kBrickCells; ++j) {
            const unsigned rows = neg[i * kBrickDim + j] | neg[i * kBrickDim + j + 1] |
                                  neg[(i + 1) * kBrickDim + j] | neg[(i + 1) * kBrickDim + j + 1];
            w |= std::uint64_t((rows | (rows >> 1)) & 0xFFu) << (8 * j);
        }
        m[i] = w;
    }
    int level = 0;
    for (int d = 1; level < kSkipLevels; ++d) {
        dilate(m);
        if (d == kSkipCells[level]) {
            std::copy(m, m + kBrickCells, out->near[level]);
            ++level;
        }
    }
}

using IterAccessor = openvdb::tree::ValueAccessor<const openvdb::FloatTree>;

/// The least and greatest of n finite values (n a multiple of 16), four lanes at a
/// time in four independent pairs of accumulators: GCC does not vectorise a float
/// min/max reduction itself (NaN ordering), and a scalar loop is bound by its
/// dependency chain (it was 8 % of a 1920×1080 frame over 19 000 leaves).
inline void valueRange(const float* v, std::size_t n, float* lo, float* hi)
{
    __m128 mn[4], mx[4];
    for (int a = 0; a < 4; ++a) mn[a] = mx[a] = _mm_loadu_ps(v + 4 * a);
    for (std::size_t i = 16; i < n; i += 16)
        for (int a = 0; a < 4; ++a) {
            const __m128 x = _mm_loadu_ps(v + i + 4 * a);
            mn[a] = _mm_min_ps(mn[a], x);
            mx[a] = _mm_max_ps(mx[a], x);
        }
    const __m128 m = _mm_min_ps(_mm_min_ps(mn[0], mn[1]), _mm_min_ps(mn[2], mn[3]));
    const __m128 M = _mm_max_ps(_mm_max_ps(mx[0], mx[1]), _mm_max_ps(mx[2], mx[3]));
    alignas(16) float a[4], b[4];
    _mm_store_ps(a, m);
    _mm_store_ps(b, M);
    *lo = std::min(std::min(a[0], a[1]), std::min(a[2], a[3]));
    *hi = std::max(std::max(b[0], b[1]), std::max(b[2], b[3]));
}

/// Per-thread state: the Embree context first (the callbacks cast it back), then
/// the accessor and the ray's index-space form.
struct VolumeContext final : Tracer::Context {
    struct Embree {
        RTCIntersectContext rtc;
        VolumeContext* self;
    } embree;
    /// The ray being traced, as the box callbacks need it (set once per ray, not per
    /// box): index-space origin, direction in voxels per world unit, and 1/direction.
    struct RayForm {
        Vec3f originIndex;
        Vec3f dirIndex;
        float invDir[3];
        float invMaxDirIndex; ///< world units per index unit along the ray's major axis
    } ray;
    bool packet = false; ///< inside rtcIntersect8: the callbacks derive `ray` from each lane
    Marcher::Accessor acc;
    std::unique_ptr<IterAccessor> iterAcc;
    explicit VolumeContext(Marcher::Accessor a) : acc(std::move(a)) {}
};

/// An Embree packet of `count` ≤ 8 rays over [0, tMax[i]]; idle lanes copy lane 0
/// and are invalid.
void packRays8(const Ray* rays, const float* tMax, int count, int valid[8], RTCRay8& r)
{
    for (int i = 0; i < 8; ++i) {
        const int src = i < count ? i : 0;
        const Ray& ray = rays[src];
        valid[i] = i < count ? -1 : 0;
        r.org_x[i] = ray.origin.x;
        r.org_y[i] = ray.origin.y;
        r.org_z[i] = ray.origin.z;
        r.dir_x[i] = ray.direction.x;
        r.dir_y[i] = ray.direction.y;
        r.dir_z[i] = ray.direction.z;
        r.tnear[i] = 0.0f;
        r.tfar[i] = tMax[src];
        r.time[i] = 0.0f;
        r.mask[i] = 0xffffffffu; // masks are compiled into Debian's Embree
        r.id[i] = unsigned(i);
        r.flags[i] = 0;
    }
}

/// While alive, the context's callbacks take their rays from the packet's lanes
/// and Embree treats the rays as coherent.
struct PacketScope {
    VolumeContext& ctx;
    explicit PacketScope(VolumeContext& c) : ctx(c)
    {
        ctx.packet = true;
        ctx.embree.rtc.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    }
    ~PacketScope()
    {
        ctx.embree.rtc.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
        ctx.packet = false;
    }
};

void throwEmbree(RTCDevice device, const char* what)
{
    const RTCError e = rtcGetDeviceError(device);
    throw Error(std::string("render: Embree ") + what + " failed (error " + std::to_string(int(e)) + ")");
}

} // namespace

struct Accelerator::Impl {
    openvdb::FloatGrid::ConstPtr surface, iterations;
    Marcher marcher;
    std::vector<Box> boxes;
    struct FreeLarge {
        void operator()(float* p) const noexcept { freeLarge(p); }
    };
    std::unique_ptr<float[], FreeLarge> bricks; ///< kBrickValues per box (uninitialised until filled)
    std::vector<SkipMasks> skipMasks;           ///< per box
    /// Per box: the `iterations` leaves (or tile values) of the 2³ leaf blocks from the
    /// box's origin, so that the colour look-up at a hit needs no tree walk.
    struct IterationBlocks {
        const float* leaf[8]; ///< block (a, b, c) at 4a + 2b + c; null for a tile
        float tile[8];        ///< the tile's value where leaf is null
    };
    std::vector<IterationBlocks> iterationBlocks;
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;

    explicit Impl(openvdb::FloatGrid::ConstPtr s, openvdb::FloatGrid::ConstPtr it)
        : surface(std::move(s)), iterations(std::move(it)), marcher(*surface)
    {
    }
    ~Impl()
    {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }

    /// Clips the ray to the box: [t0, t1] ∩ [tnear, tfar]; false when empty. `invDir`
    /// is 1/dir (±inf for an axis-parallel ray: the slab test still holds).
    static bool clip(const Box& b, const float org[3], const float invDir[3], float tnear,
                     float tfar, float* t0, float* t1)
    {
        float lo = tnear, hi = tfar;
        for (int a = 0; a < 3; ++a) {
            const float inv = invDir[a];
            float ta = (b.lo[a] - org[a]) * inv, tb = (b.hi[a] - org[a]) * inv;
            if (ta > tb) std::swap(ta, tb);
            lo = std::max(lo, ta);
            hi = std::min(hi, tb);
        }
        *t0 = lo;
        *t1 = hi;
        return lo <= hi;
    }

    /// Marches the context's ray (world origin `org`) through box `primID` over
    /// [tnear, tfar]; `anyHit`: stop at the first sign change, unrefined.
    bool marchBox(VolumeContext& ctx, unsigned primID, const float org[3], float tnear, float tfar,
                  float* tHit, bool anyHit) const
    {
        float t0, t1;
        if (!clip(boxes[primID], org, ctx.ray.invDir, tnear, tfar, &t0, &t1)) return false;
        const unsigned long long c0 = ctx.counters.timing ? __rdtsc() : 0;
        const Box& box = boxes[primID];
        const Vec3f o = ctx.ray.originIndex - Vec3f(box.origin[0], box.origin[1], box.origin[2]);
        const Vec3f d = ctx.ray.dirIndex;
        const float* brick = bricks.get() + box.offset;
        const SkipMasks& masks = skipMasks[primID];
        const float invMaxDir = ctx.ray.invMaxDirIndex;
        const auto skip = [&](float t) __attribute__((always_inline)) {
            const int i = std::min(int(o.x + d.x * t), kBrickCells - 1),
                      j = std::min(int(o.y + d.y * t), kBrickCells - 1),
                      k = std::min(int(o.z + d.z * t), kBrickCells - 1);
            const int bit = 8 * j + k;
            for (int m = kSkipLevels - 1; m >= 0; --m)
                if (!((masks.near[m][i] >> bit) & 1u)) return (float(kSkipCells[m]) - 1e-3f) * invMaxDir;
            return 0.0f;
        };
        const bool hit = march::sphereTrace(
            [&](float t) __attribute__((always_inline)) { return brickSample(brick, o.x + d.x * t, o.y + d.y * t, o.z + d.z * t); },
            t0, t1, marcher.voxelSize(), tHit, &ctx.counters.steps, anyHit, skip);
        ++ctx.counters.boxes;
        if (ctx.counters.timing) ctx.counters.marchCycles += __rdtsc() - c0;
        return hit;
    }

    /// One lane of a packet for marchBox4: its world origin, direction and [tnear, tfar].
    struct Lane {
        float org[3];
        Vec3f dir;
        float tnear, tfar;
    };

    /// marchBox for up to four lanes of a packet in one box, in SSE lockstep: the
    /// sphere traces are chains of dependent loads and arithmetic, and four of them
    /// side by side overlap where one alone waits. Every lane computes what marchBox
    /// computes for it, operation for operation (the same roundings: no FMA, the
    /// same order; max/min on positive finite values), so its hit is marchBox's,
    /// bitwise; tests/render/accelerator_test.cpp checks packets against single rays.
    void marchBox4(VolumeContext& ctx, unsigned primID, const Lane* lanes, int count, bool anyHit, bool* hit,
                   float* tHit) const
    {
        const Box& box = boxes[primID];
        const float* brick = bricks.get() + box.offset;
        const SkipMasks& masks = skipMasks[primID];
        const float voxel = marcher.voxelSize();
        const unsigned long long c0 = ctx.counters.timing ? __rdtsc() : 0;
        alignas(16) float ox[4] = {}, oy[4] = {}, oz[4] = {}, dx[4] = {}, dy[4] = {}, dz[4] = {};
        alignas(16) float t[4] = {}, t1[4] = {}, invMaxDir[4] = {};
        bool active[4] = {false, false, false, false};
        for (int l = 0; l < count; ++l) {
            hit[l] = false;
            const VolumeContext::RayForm f = rayForm(Vec3f(lanes[l].org[0], lanes[l].org[1], lanes[l].org[2]),
                                                     lanes[l].dir);
            float a, b;
            if (!clip(box, lanes[l].org, f.invDir, lanes[l].tnear, lanes[l].tfar, &a, &b)) continue;
            const Vec3f o = f.originIndex - Vec3f(box.origin[0], box.origin[1], box.origin[2]);
            ox[l] = o.x, oy[l] = o.y, oz[l] = o.z;
            dx[l] = f.dirIndex.x, dy[l] = f.dirIndex.y, dz[l] = f.dirIndex.z;
            t[l] = a, t1[l] = b, invMaxDir[l] = f.invMaxDirIndex;
            active[l] = true;
            ++ctx.counters.boxes;
        }
        const __m128 vox = _mm_load_ps(ox), voy = _mm_load_ps(oy), voz = _mm_load_ps(oz);
        const __m128 vdx = _mm_load_ps(dx), vdy = _mm_load_ps(dy), vdz = _mm_load_ps(dz);
        const __m128i seven = _mm_set1_epi32(kBrickCells - 1);
        alignas(16) int ci[4], cj[4], ck[4];
        // s at t for the active lanes (0 for the others), and their cells in ci/cj/ck.
        const auto sample4 = [&](__m128 vt) __attribute__((always_inline)) {
            const __m128 x = _mm_add_ps(vox, _mm_mul_ps(vdx, vt));
            const __m128 y = _mm_add_ps(voy, _mm_mul_ps(vdy, vt));
            const __m128 z = _mm_add_ps(voz, _mm_mul_ps(vdz, vt));
            const auto cell = [&](__m128 q) {
                const __m128i i = _mm_cvttps_epi32(q);
                const __m128i over = _mm_cmpgt_epi32(i, seven);
                return _mm_or_si128(_mm_and_si128(over, seven), _mm_andnot_si128(over, i)); // min(i, 7)
            };
            const __m128i i = cell(x), j = cell(y), k = cell(z);
            const __m128 u = _mm_sub_ps(x, _mm_cvtepi32_ps(i)), v = _mm_sub_ps(y, _mm_cvtepi32_ps(j)),
                         w = _mm_sub_ps(z, _mm_cvtepi32_ps(k));
            _mm_store_si128(reinterpret_cast<__m128i*>(ci), i);
            _mm_store_si128(reinterpret_cast<__m128i*>(cj), j);
            _mm_store_si128(reinterpret_cast<__m128i*>(ck), k);
            constexpr int sx = kBrickDim * kBrickDim, sy = kBrickDim;
            alignas(16) float c[8][4] = {};
            for (int l = 0; l < 4; ++l) {
                if (!active[l]) continue;
                const float* p = brick + (ci[l] * kBrickDim + cj[l]) * kBrickDim + ck[l];
                c[0][l] = p[0], c[1][l] = p[1], c[2][l] = p[sy], c[3][l] = p[sy + 1];
                c[4][l] = p[sx], c[5][l] = p[sx + 1], c[6][l] = p[sx + sy], c[7][l] = p[sx + sy + 1];
            }
            const auto lerp = [](__m128 a, __m128 b, __m128 f) { return _mm_add_ps(a, _mm_mul_ps(f, _mm_sub_ps(b, a))); };
            const __m128 c00 = lerp(_mm_load_ps(c[0]), _mm_load_ps(c[1]), w);
            const __m128 c01 = lerp(_mm_load_ps(c[2]), _mm_load_ps(c[3]), w);
            const __m128 c10 = lerp(_mm_load_ps(c[4]), _mm_load_ps(c[5]), w);
            const __m128 c11 = lerp(_mm_load_ps(c[6]), _mm_load_ps(c[7]), w);
            return lerp(lerp(c00, c01, v), lerp(c10, c11, v), u);
        };
        __m128 vt = _mm_load_ps(t);
        const __m128 vt1 = _mm_load_ps(t1);
        alignas(16) float sv[4], tn[4], snv[4], skip[4];
        _mm_store_ps(sv, sample4(vt));
        unsigned steps = 0;
        int live = 0;
        for (int l = 0; l < 4; ++l) {
            if (!active[l]) continue;
            ++steps;
            if (sv[l] <= 0.0f) { // starts inside: hit at the entry
                hit[l] = true;
                tHit[l] = t[l];
                active[l] = false;
            } else if (!(t[l] < t1[l])) {
                active[l] = false;
            } else {
                ++live;
            }
        }
        const __m128 safety = _mm_set1_ps(march::kSafety), minStep = _mm_set1_ps(march::kMinStep * voxel);
        while (live > 0) {
            // Skip distances of the current points' cells (ci/cj/ck hold them).
            for (int l = 0; l < 4; ++l) {
                skip[l] = 0.0f;
                if (!active[l]) continue;
                const int bit = 8 * cj[l] + ck[l];
                for (int m = kSkipLevels - 1; m >= 0; --m)
                    if (!((masks.near[m][ci[l]] >> bit) & 1u)) {
                        skip[l] = (float(kSkipCells[m]) - 1e-3f) * invMaxDir[l];
                        break;
                    }
            }
            const __m128 s4 = _mm_load_ps(sv);
            const __m128 step = _mm_max_ps(_mm_max_ps(_mm_mul_ps(safety, s4), minStep), _mm_load_ps(skip));
            const __m128 vtn = _mm_min_ps(_mm_add_ps(vt, step), vt1);
            _mm_store_ps(tn, vtn);
            _mm_store_ps(snv, sample4(vtn));
            _mm_store_ps(t, vt);
            for (int l = 0; l < 4; ++l) {
                if (!active[l]) continue;
                ++steps;
                if (snv[l] <= 0.0f) {
                    hit[l] = true;
                    if (anyHit) {
                        tHit[l] = tn[l];
                    } else {
                        const float ol[3] = {ox[l], oy[l], oz[l]}, dl[3] = {dx[l], dy[l], dz[l]};
                        tHit[l] = march::refine(
                            [&](float q) {
                                return brickSample(brick, ol[0] + dl[0] * q, ol[1] + dl[1] * q, ol[2] + dl[2] * q);
                            },
                            t[l], sv[l], tn[l], snv[l], voxel);
                    }
                    active[l] = false;
                    --live;
                    continue;
                }
                t[l] = tn[l];
                sv[l] = snv[l];
                if (!(t[l] < t1[l])) {
                    active[l] = false;
                    --live;
                }
            }
            vt = _mm_load_ps(t);
        }
        ctx.counters.steps += steps;
        if (ctx.counters.timing) ctx.counters.marchCycles += __rdtsc() - c0;
    }

    /// Marches the valid lanes of a packet of n rays through box primID in groups
    /// of four and calls onHit(lane, t) for each lane that hits.
    template <typename OnHit>
    void forLaneGroups(VolumeContext& ctx, const int* valid, unsigned n, RTCRayN* rays, unsigned primID,
                       bool anyHit, const OnHit& onHit) const
    {
        Lane lanes[4];
        unsigned index[4];
        int count = 0;
        const auto flush = [&] {
            bool hit[4];
            float t[4];
            marchBox4(ctx, primID, lanes, count, anyHit, hit, t);
            for (int l = 0; l < count; ++l)
                if (hit[l]) onHit(index[l], t[l]);
            count = 0;
        };
        for (unsigned i = 0; i < n; ++i) {
            if (!valid[i]) continue;
            Lane& lane = lanes[count];
            lane.org[0] = RTCRayN_org_x(rays, n, i);
            lane.org[1] = RTCRayN_org_y(rays, n, i);
            lane.org[2] = RTCRayN_org_z(rays, n, i);
            lane.dir = Vec3f(RTCRayN_dir_x(rays, n, i), RTCRayN_dir_y(rays, n, i), RTCRayN_dir_z(rays, n, i));
            lane.tnear = RTCRayN_tnear(rays, n, i);
            lane.tfar = RTCRayN_tfar(rays, n, i);
            index[count++] = i;
            if (count == 4) flush();
        }
        if (count > 0) flush();
    }

    static void boundsCallback(const RTCBoundsFunctionArguments* args)
    {
        const Impl* self = static_cast<const Impl*>(args->geometryUserPtr);
        const Box& b = self->boxes[args->primID];
        RTCBounds* out = args->bounds_o;
        out->lower_x = b.lo[0];
        out->lower_y = b.lo[1];
        out->lower_z = b.lo[2];
        out->upper_x = b.hi[0];
        out->upper_y = b.hi[1];
        out->upper_z = b.hi[2];
    }

    static void intersectCallback(const RTCIntersectFunctionNArguments* args)
    {
        const Impl* self = static_cast<const Impl*>(args->geometryUserPtr);
        VolumeContext& ctx = *reinterpret_cast<VolumeContext::Embree*>(args->context)->self;
        if (ctx.packet) {
            // A packet (rtcIntersect8): its valid lanes, four at a time (marchBox4).
            const unsigned n = args->N;
            RTCRayN* rays = RTCRayHitN_RayN(args->rayhit, n);
            RTCHitN* hits = RTCRayHitN_HitN(args->rayhit, n);
            self->forLaneGroups(ctx, args->valid, n, rays, args->primID, false, [&](unsigned i, float t) {
                float& tfar = RTCRayN_tfar(rays, n, i);
                if (!(t < tfar)) return;
                tfar = t;
                RTCHitN_geomID(hits, n, i) = args->geomID;
                RTCHitN_primID(hits, n, i) = args->primID;
                RTCHitN_instID(hits, n, i, 0) = RTC_INVALID_GEOMETRY_ID;
                RTCHitN_u(hits, n, i) = RTCHitN_v(hits, n, i) = 0.0f;
                RTCHitN_Ng_x(hits, n, i) = -RTCRayN_dir_x(rays, n, i);
                RTCHitN_Ng_y(hits, n, i) = -RTCRayN_dir_y(rays, n, i);
                RTCHitN_Ng_z(hits, n, i) = -RTCRayN_dir_z(rays, n, i);
            });
            return;
        }
        if (!args->valid[0]) return;
        RTCRayHit* rh = reinterpret_cast<RTCRayHit*>(args->rayhit); // N == 1 (rtcIntersect1)
        RTCRay& ray = rh->ray;
        const float org[3] = {ray.org_x, ray.org_y, ray.org_z};
        float t;
        if (self->marchBox(ctx, args->primID, org, ray.tnear, ray.tfar, &t, false) && t < ray.tfar) {
            ray.tfar = t;
            rh->hit.geomID = args->geomID;
            rh->hit.primID = args->primID;
            rh->hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
            rh->hit.u = rh->hit.v = 0.0f;
            rh->hit.Ng_x = -ray.dir_x; // the shading normal comes from the grid gradient
            rh->hit.Ng_y = -ray.dir_y;
            rh->hit.Ng_z = -ray.dir_z;
        }
    }

    static void occludedCallback(const RTCOccludedFunctionNArguments* args)
    {
        const Impl* self = static_cast<const Impl*>(args->geometryUserPtr);
        VolumeContext& ctx = *reinterpret_cast<VolumeContext::Embree*>(args->context)->self;
        if (ctx.packet) {
            // A packet (rtcOccluded8): its valid lanes, four at a time (marchBox4).
            const unsigned n = args->N;
            RTCRayN* rays = args->ray;
            self->forLaneGroups(ctx, args->valid, n, rays, args->primID, true, [&](unsigned i, float) {
                RTCRayN_tfar(rays, n, i) = -std::numeric_limits<float>::infinity();
            });
            return;
        }
        if (!args->valid[0]) return;
        RTCRay& ray = *reinterpret_cast<RTCRay*>(args->ray);
        const float org[3] = {ray.org_x, ray.org_y, ray.org_z};
        float t;
        if (self->marchBox(ctx, args->primID, org, ray.tnear, ray.tfar, &t, true))
            ray.tfar = -std::numeric_limits<float>::infinity();
    }

    /// Fills the brick whose first value is at index `origin` (a leaf origin); returns
    /// true when it holds both signs (s ≤ 0 and s > 0), i.e. it may hold surface.
    static bool fillBrick(Marcher::Accessor& acc, const openvdb::Coord& origin, float* out,
                          std::uint16_t* neg = nullptr)
    {
        const float* leaves[2][2][2];
        float tiles[2][2][2];
        for (int a = 0; a < 2; ++a)
            for (int b = 0; b < 2; ++b)
                for (int c = 0; c < 2; ++c) {
                    const openvdb::Coord q = origin.offsetBy(a * kBrickCells, b * kBrickCells, c * kBrickCells);
                    const Marcher::LeafType* leaf = acc.probeConstLeaf(q);
                    leaves[a][b][c] = leaf ? leaf->buffer().data() : nullptr;
                    tiles[a][b][c] = leaf ? 0.0f : acc.getValue(q);
                }
        float lo = std::numeric_limits<float>::max(), hi = -lo;
        float* o = out;
        for (int i = 0; i < kBrickDim; ++i)
            for (int j = 0; j < kBrickDim; ++j) {
                const int a = i >> 3, b = j >> 3;
                const float* row0 = leaves[a][b][0];
                const float* row1 = leaves[a][b][1];
                const int base = ((i & 7) << 6) | ((j & 7) << 3);
                for (int k = 0; k < kBrickCells; ++k) o[k] = row0 ? row0[base + k] : tiles[a][b][0];
                o[kBrickCells] = row1 ? row1[base] : tiles[a][b][1];
                for (int k = 0; k < kBrickDim; ++k) {
                    lo = std::min(lo, o[k]);
                    hi = std::max(hi, o[k]);
                }
                if (neg) {
                    unsigned bits = 0;
                    for (int k = 0; k < kBrickDim; ++k) bits |= unsigned(o[k] <= 0.0f) << k;
                    neg[i * kBrickDim + j] = std::uint16_t(bits);
                }
                o += kBrickDim;
            }
        return lo <= 0.0f && hi > 0.0f;
    }

    /// For a brick whose first 8³ values (the block at `origin`) all have one sign:
    /// true when one of its other values (the layers i = 8, j = 8 or k = 8, from the
    /// neighbouring leaves or tiles) has the other sign: ≤ 0 when `negative`, else > 0.
    /// The same answer as fillBrick's for such a brick, reading 217 values, not 729.
    static bool faceHasSign(Marcher::Accessor& acc, const openvdb::Coord& origin, bool negative)
    {
        const auto opposite = [negative](float v) { return negative ? v <= 0.0f : v > 0.0f; };
        const float* leaves[2][2][2];
        float tiles[2][2][2];
        for (int a = 0; a < 2; ++a)
            for (int b = 0; b < 2; ++b)
                for (int c = 0; c < 2; ++c) {
                    if (a + b + c == 0) continue; // the block itself: one sign
                    const openvdb::Coord q = origin.offsetBy(a * kBrickCells, b * kBrickCells, c * kBrickCells);
                    const Marcher::LeafType* leaf = acc.probeConstLeaf(q);
                    leaves[a][b][c] = leaf ? leaf->buffer().data() : nullptr;
                    tiles[a][b][c] = leaf ? 0.0f : acc.getValue(q);
                }
        for (int i = 0; i < kBrickDim; ++i)
            for (int j = 0; j < kBrickDim; ++j) {
                const int a = i >> 3, b = j >> 3;
                const int base = ((i & 7) << 6) | ((j & 7) << 3);
                if (a + b > 0) {
                    const float* row0 = leaves[a][b][0];
                    if (row0) {
                        for (int k = 0; k < kBrickCells; ++k)
                            if (opposite(row0[base + k])) return true;
                    } else if (opposite(tiles[a][b][0])) {
                        return true;
                    }
                }
                const float* row1 = leaves[a][b][1];
                if (opposite(row1 ? row1[base] : tiles[a][b][1])) return true;
            }
        return false;
    }

    void collectBoxes()
    {
        const openvdb::FloatTree& tree = surface->tree();
        // Candidate bricks: every leaf, and the leaf-sized blocks below it on −x/−y/−z
        // that are outside tiles (s > 0) when the leaf holds s ≤ 0: a crossing
        // between such a tile and the leaf's first layer lies in the cells of the
        // block below. (Interior tiles next to interior voxels hold no crossing.)
        std::vector<const Marcher::LeafType*> leaves;
        leaves.reserve(tree.leafCount());
        tree.getNodes(leaves); // the tree's order, as its leaf iterator (faster than it)
        std::vector<openvdb::Coord> candidates(leaves.size());
        std::vector<unsigned char> keep(leaves.size(), 0);
        tbb::enumerable_thread_specific<std::vector<openvdb::Coord>> extra;
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves.size(), 64),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              Marcher::Accessor acc(tree);
                              auto& more = extra.local();
                              for (std::size_t i = r.begin(); i != r.end(); ++i) {
                                  const Marcher::LeafType& leaf = *leaves[i];
                                  const openvdb::Coord o = leaf.origin();
                                  candidates[i] = o;
                                  const float* data = leaf.buffer().data();
                                  float lo, hi;
                                  valueRange(data, Marcher::LeafType::SIZE, &lo, &hi);
                                  // Both signs in the leaf: keep without filling; else the
                                  // crossing can only be in the last layer of cells.
                                  keep[i] = (lo <= 0.0f && hi > 0.0f) || faceHasSign(acc, o, lo > 0.0f);
                                  if (lo > 0.0f) continue;
                                  for (int d = 1; d < 8; ++d) {
                                      const openvdb::Coord q = o.offsetBy(-(d & 1) * kBrickCells,
                                                                          -((d >> 1) & 1) * kBrickCells,
                                                                          -((d >> 2) & 1) * kBrickCells);
                                      if (!acc.probeConstLeaf(q) && acc.getValue(q) > 0.0f &&
                                          faceHasSign(acc, q, true))
                                          more.push_back(q);
                                  }
                              }
                          });
        std::vector<openvdb::Coord> kept;
        for (std::size_t i = 0; i < candidates.size(); ++i)
            if (keep[i]) kept.push_back(candidates[i]);
        for (const auto& more : extra) kept.insert(kept.end(), more.begin(), more.end());
        std::sort(kept.begin(), kept.end()); // one order for any thread count
        kept.erase(std::unique(kept.begin(), kept.end()), kept.end());
        boxes.resize(kept.size());
        skipMasks.resize(kept.size());
        if (iterations) iterationBlocks.resize(kept.size());
        // Not value-initialised: the parallel fill below touches (and faults in) the pages.
        bricks.reset(static_cast<float*>(allocateLarge(kept.size() * sizeof(float) * kBrickValues)));
        const openvdb::math::Transform& xform = surface->transform();
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, kept.size(), 256),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              Marcher::Accessor acc(tree);
                              std::unique_ptr<IterAccessor> iterAcc;
                              if (iterations) iterAcc = std::make_unique<IterAccessor>(iterations->tree());
                              for (std::size_t i = r.begin(); i != r.end(); ++i) {
                                  if (iterAcc) {
                                      IterationBlocks& blocks = iterationBlocks[i];
                                      for (int n = 0; n < 8; ++n) {
                                          const openvdb::Coord q =
                                              kept[i].offsetBy((n >> 2) * kBrickCells, ((n >> 1) & 1) * kBrickCells,
                                                               (n & 1) * kBrickCells);
                                          const auto* leaf = iterAcc->probeConstLeaf(q);
                                          blocks.leaf[n] = leaf ? leaf->buffer().data() : nullptr;
                                          blocks.tile[n] = leaf ? 0.0f : iterAcc->getValue(q);
                                      }
                                  }
                                  Box& b = boxes[i];
                                  b.offset = std::uint32_t(i * kBrickValues);
                                  std::uint16_t neg[kBrickDim * kBrickDim];
                                  fillBrick(acc, kept[i], bricks.get() + b.offset, neg);
                                  buildSkipMasks(neg, &skipMasks[i]);
                                  const openvdb::Vec3d lo = xform.indexToWorld(kept[i].asVec3d());
                                  const openvdb::Vec3d hi =
                                      xform.indexToWorld(kept[i].asVec3d() + openvdb::Vec3d(kBrickCells));
                                  for (int a = 0; a < 3; ++a) {
                                      b.lo[a] = float(std::min(lo[a], hi[a]));
                                      b.hi[a] = float(std::max(lo[a], hi[a]));
                                      b.origin[a] = float(kept[i][a]);
                                  }
                              }
                          });
    }

    void buildScene()
    {
        device = rtcNewDevice("threads=0");
        if (!device) throwEmbree(nullptr, "rtcNewDevice");
        scene = rtcNewScene(device);
        rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
        rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
        if (!boxes.empty()) {
            RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
            rtcSetGeometryUserPrimitiveCount(geom, unsigned(boxes.size()));
            rtcSetGeometryUserData(geom, this);
            rtcSetGeometryBoundsFunction(geom, &Impl::boundsCallback, this);
            rtcSetGeometryIntersectFunction(geom, &Impl::intersectCallback);
            rtcSetGeometryOccludedFunction(geom, &Impl::occludedCallback);
            rtcCommitGeometry(geom);
            rtcAttachGeometry(scene, geom);
            rtcReleaseGeometry(geom);
        }
        tbb::this_task_arena::isolate([&] { rtcCommitScene(scene); });
        if (rtcGetDeviceError(device) != RTC_ERROR_NONE) throwEmbree(device, "scene commit");
    }

    /// The form of the ray (origin, direction) that the box callbacks march with.
    VolumeContext::RayForm rayForm(const Vec3f& origin, const Vec3f& direction) const
    {
        VolumeContext::RayForm f;
        f.originIndex = marcher.indexFromWorld(origin);
        const float inv = 1.0f / marcher.voxelSize();
        f.dirIndex = Vec3f(direction.x * inv, direction.y * inv, direction.z * inv);
        f.invMaxDirIndex =
            1.0f / std::max(std::fabs(f.dirIndex.x), std::max(std::fabs(f.dirIndex.y), std::fabs(f.dirIndex.z)));
        f.invDir[0] = 1.0f / direction.x;
        f.invDir[1] = 1.0f / direction.y;
        f.invDir[2] = 1.0f / direction.z;
        return f;
    }

    /// The hit record of a ray that hit box `primID` at distance t: position,
    /// normal (central differences in the brick, or through the tree at its edges)
    /// and iteration count.
    void finishHit(VolumeContext& ctx, const Ray& ray, float t, unsigned primID, Hit* hit) const
    {
        hit->t = t;
        hit->position = ray.at(hit->t);
        const Vec3f index = marcher.indexFromWorld(hit->position);
        const Box& box = boxes[primID];
        const Vec3f local = index - Vec3f(box.origin[0], box.origin[1], box.origin[2]);
        // Central differences (±½ voxel) of the trilinear field: each sample from the
        // brick when it lies in the brick's cells, else through the tree (near a face
        // of the brick, one sample of a pair at most).
        const float* b = bricks.get() + box.offset;
        const auto sample = [&](float dx, float dy, float dz) {
            const float x = local.x + dx, y = local.y + dy, z = local.z + dz;
            constexpr float top = float(kBrickCells);
            if (x >= 0.0f && y >= 0.0f && z >= 0.0f && x <= top && y <= top && z <= top)
                return brickSample(b, x, y, z);
            return marcher.sample(ctx.acc, Vec3f(index.x + dx, index.y + dy, index.z + dz));
        };
        const Vec3f g(sample(0.5f, 0, 0) - sample(-0.5f, 0, 0), sample(0, 0.5f, 0) - sample(0, -0.5f, 0),
                      sample(0, 0, 0.5f) - sample(0, 0, -0.5f));
        const float len = length(g);
        hit->normal = len > 0.0f ? g / len : -ray.direction;
        hit->iterations = ctx.iterAcc ? iterationsAt(ctx, primID, index) : 0.0f;
    }

    /// The trilinear `iterations` value at an index-space point of box `primID`: from
    /// the box's leaf when the cell's eight corners lie in it (the arithmetic of
    /// Marcher::trilinearOf, so the same value), else through the tree.
    float iterationsAt(VolumeContext& ctx, unsigned primID, const Vec3f& index) const
    {
        const float fx = std::floor(index.x), fy = std::floor(index.y), fz = std::floor(index.z);
        const Box& box = boxes[primID];
        const int i = int(fx) - int(box.origin[0]), j = int(fy) - int(box.origin[1]),
                  k = int(fz) - int(box.origin[2]);
        if (unsigned(i) >= unsigned(kBrickCells) || unsigned(j) >= unsigned(kBrickCells) ||
            unsigned(k) >= unsigned(kBrickCells))
            return Marcher::trilinearOf(*ctx.iterAcc, index.x, index.y, index.z);
        const IterationBlocks& blocks = iterationBlocks[primID];
        float c[8];
        for (int n = 0; n < 8; ++n) {
            const int x = i + (n >> 2), y = j + ((n >> 1) & 1), z = k + (n & 1);
            const int block = ((x >> 3) << 2) | ((y >> 3) << 1) | (z >> 3);
            const float* leaf = blocks.leaf[block];
            c[n] = leaf ? leaf[((x & 7) << 6) | ((y & 7) << 3) | (z & 7)] : blocks.tile[block];
        }
        return Marcher::lerpCorners(c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], index.x - fx, index.y - fy,
                                    index.z - fz);
    }

    /// Sets the Embree ray and the context's form of it for the box callbacks.
    void initRay(VolumeContext& ctx, RTCRay& r, const Ray& ray, float tMin, float tMax) const
    {
        ctx.ray = rayForm(ray.origin, ray.direction);
        r.org_x = ray.origin.x;
        r.org_y = ray.origin.y;
        r.org_z = ray.origin.z;
        r.dir_x = ray.direction.x;
        r.dir_y = ray.direction.y;
        r.dir_z = ray.direction.z;
        r.tnear = tMin;
        r.tfar = tMax;
        r.time = 0.0f;
        r.mask = 0xffffffffu; // masks are compiled into Debian's Embree
        r.id = 0;
        r.flags = 0;
    }
};

Accelerator::Accelerator(openvdb::FloatGrid::ConstPtr surface, openvdb::FloatGrid::ConstPtr iterations)
{
    if (!surface) throw ValueError("render: the volume has no surface grid");
    mImpl = std::make_unique<Impl>(std::move(surface), std::move(iterations));
    mImpl->collectBoxes();
    mImpl->buildScene();
}

Accelerator::~Accelerator() = default;

Tracer::Context* Accelerator::newContext() const
{
    auto* ctx = new VolumeContext(mImpl->marcher.accessor());
    rtcInitIntersectContext(&ctx->embree.rtc);
    ctx->embree.self = ctx;
    if (mImpl->iterations) ctx->iterAcc = std::make_unique<IterAccessor>(mImpl->iterations->tree());
    return ctx;
}

bool Accelerator::intersect(Context& base, const Ray& ray, float tMin, float tMax, Hit* hit) const
{
    auto& ctx = static_cast<VolumeContext&>(base);
    if (mImpl->boxes.empty()) return false;
    const unsigned long long c0 = ctx.counters.timing ? __rdtsc() : 0;
    RTCRayHit rh;
    mImpl->initRay(ctx, rh.ray, ray, tMin, tMax);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(mImpl->scene, &ctx.embree.rtc, &rh);
    bool found = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
    if (found) {
        const unsigned long long c1 = ctx.counters.timing ? __rdtsc() : 0;
        mImpl->finishHit(ctx, ray, rh.ray.tfar, rh.hit.primID, hit);
        if (ctx.counters.timing) ctx.counters.marchCycles += __rdtsc() - c1;
    }
    if (ctx.counters.timing) ctx.counters.traceCycles += __rdtsc() - c0;
    return found;
}

void Accelerator::intersect8(Context& base, const Ray* rays, int count, float tMax, Hit* hits,
                             bool* found) const
{
    auto& ctx = static_cast<VolumeContext&>(base);
    if (mImpl->boxes.empty()) {
        std::fill(found, found + count, false);
        return;
    }
    const unsigned long long c0 = ctx.counters.timing ? __rdtsc() : 0;
    alignas(32) int valid[8];
    alignas(32) RTCRayHit8 rh;
    const float far[8] = {tMax, tMax, tMax, tMax, tMax, tMax, tMax, tMax};
    packRays8(rays, far, count, valid, rh.ray);
    for (int i = 0; i < 8; ++i) {
        rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID[i] = RTC_INVALID_GEOMETRY_ID;
    }
    {
        const PacketScope scope(ctx);
        rtcIntersect8(valid, mImpl->scene, &ctx.embree.rtc, &rh);
    }
    const unsigned long long c1 = ctx.counters.timing ? __rdtsc() : 0;
    for (int i = 0; i < count; ++i) {
        found[i] = rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
        if (found[i]) mImpl->finishHit(ctx, rays[i], rh.ray.tfar[i], rh.hit.primID[i], &hits[i]);
    }
    if (ctx.counters.timing) {
        const unsigned long long c2 = __rdtsc();
        ctx.counters.marchCycles += c2 - c1;
        ctx.counters.traceCycles += c2 - c0;
    }
}

bool Accelerator::isOccluded(Context& base, const Ray& ray, float tMin, float tMax) const
{
    auto& ctx = static_cast<VolumeContext&>(base);
    if (mImpl->boxes.empty()) return false;
    const unsigned long long c0 = ctx.counters.timing ? __rdtsc() : 0;
    RTCRay r;
    mImpl->initRay(ctx, r, ray, tMin, tMax);
    rtcOccluded1(mImpl->scene, &ctx.embree.rtc, &r);
    if (ctx.counters.timing) ctx.counters.traceCycles += __rdtsc() - c0;
    return r.tfar < 0.0f;
}

void Accelerator::occluded8(Context& base, const Ray* rays, const float* tMax, int count, bool* occluded) const
{
    auto& ctx = static_cast<VolumeContext&>(base);
    if (mImpl->boxes.empty()) {
        std::fill(occluded, occluded + count, false);
        return;
    }
    const unsigned long long c0 = ctx.counters.timing ? __rdtsc() : 0;
    alignas(32) int valid[8];
    alignas(32) RTCRay8 r;
    packRays8(rays, tMax, count, valid, r);
    {
        const PacketScope scope(ctx);
        rtcOccluded8(valid, mImpl->scene, &ctx.embree.rtc, &r);
    }
    for (int i = 0; i < count; ++i) occluded[i] = r.tfar[i] < 0.0f;
    if (ctx.counters.timing) ctx.counters.traceCycles += __rdtsc() - c0;
}

bool Accelerator::isInside(Context& base, const Vec3f& p) const
{
    auto& ctx = static_cast<VolumeContext&>(base);
    return mImpl->marcher.sample(ctx.acc, mImpl->marcher.indexFromWorld(p)) < 0.0f;
}

float Accelerator::voxelSize() const { return mImpl->marcher.voxelSize(); }

std::size_t Accelerator::boxCount() const { return mImpl->boxes.size(); }

bool Accelerator::isOver(const openvdb::FloatGrid::ConstPtr& surface,
                         const openvdb::FloatGrid::ConstPtr& iterations) const
{
    return mImpl->surface == surface && mImpl->iterations == iterations;
}

} // namespace hamilton::render
