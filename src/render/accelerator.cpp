#include "render/accelerator.h"

#include "util/error.h"
#include "util/parallel.h"
#include "render/brick.h"
#include "render/brick_march.h"
#include "render/hit.h"

#include <embree3/rtcore.h>
#include <x86intrin.h>

#include <algorithm>
#include <limits>
#include <string>

namespace hamilton::render {

namespace {

using detail::BrickSet;
using detail::Lane;

/// Per-thread state: the Embree context first (the callbacks cast it back), then
/// the accessors and the ray's index-space form.
struct VolumeContext final : Tracer::Context {
    struct Embree {
        RTCIntersectContext rtc;
        VolumeContext* self;
    } embree;
    detail::RayForm ray; ///< the ray being traced (set once per ray, not per box)
    bool packet = false; ///< inside rtcIntersect8: the callbacks derive `ray` from each lane
    Marcher::Accessor acc;
    std::unique_ptr<Marcher::Accessor> iterAcc; ///< of the `iterations` tree, when there is one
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
    BrickSet bricks;
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;

    Impl(openvdb::FloatGrid::ConstPtr s, openvdb::FloatGrid::ConstPtr it, LargeBuffer brickMemory)
        : surface(std::move(s)), iterations(std::move(it)), marcher(*surface),
          bricks(detail::buildBricks(*surface, iterations.get(), std::move(brickMemory)))
    {
    }
    ~Impl()
    {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }

    /// Marches the context's ray (world origin `org`) through box `primID` over
    /// [tnear, tfar] (detail::marchBox).
    bool marchBox(VolumeContext& ctx, unsigned primID, const float org[3], float tnear, float tfar, bool anyHit,
                  float* tHit) const
    {
        bricks.prepare(primID, ctx.acc, ctx.iterAcc.get()); // filled when first entered
        return detail::marchBox(bricks, primID, ctx.ray, org, tnear, tfar, marcher.voxelSize(), anyHit, ctx.counters,
                                tHit);
    }

    /// The hit record of a ray that hit box `primID` at distance t (detail::finishHit).
    void finishHit(VolumeContext& ctx, const Ray& ray, float t, unsigned primID, Hit* hit) const
    {
        detail::finishHit(bricks, marcher, ctx.acc, ctx.iterAcc.get(), ray, t, primID, hit);
    }

    /// Marches the valid lanes of a packet of n rays through box primID in groups
    /// of eight (marchLaneGroup: eight in lockstep with AVX2, else four) and calls
    /// onHit(lane, t) for each lane that hits.
    template <typename OnHit>
    void forLaneGroups(VolumeContext& ctx, const int* valid, unsigned n, RTCRayN* rays, unsigned primID,
                       bool anyHit, const OnHit& onHit) const
    {
        const int width = detail::marchWidth(), group = 8;
        Lane lanes[8];
        unsigned index[8];
        int count = 0;
        const auto flush = [&] {
            bool hit[8];
            float t[8];
            bricks.prepare(primID, ctx.acc, ctx.iterAcc.get()); // filled when first entered
            detail::marchLaneGroup(bricks, marcher, primID, lanes, count, anyHit, width, ctx.counters, hit, t);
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
            if (count == group) flush();
        }
        if (count > 0) flush();
    }

    /// Embree's bounds of box primID: its world bounds.
    static void boundsCallback(const RTCBoundsFunctionArguments* args)
    {
        const Impl* self = static_cast<const Impl*>(args->geometryUserPtr);
        const detail::Box& b = self->bricks.boxes[args->primID];
        RTCBounds* out = args->bounds_o;
        out->lower_x = b.lo[0];
        out->lower_y = b.lo[1];
        out->lower_z = b.lo[2];
        out->upper_x = b.hi[0];
        out->upper_y = b.hi[1];
        out->upper_z = b.hi[2];
    }

    /// Embree's intersect of a ray or packet with box primID: marches it and, on a
    /// nearer hit, shrinks tfar and records the hit.
    static void intersectCallback(const RTCIntersectFunctionNArguments* args)
    {
        const Impl* self = static_cast<const Impl*>(args->geometryUserPtr);
        VolumeContext& ctx = *reinterpret_cast<VolumeContext::Embree*>(args->context)->self;
        if (ctx.packet) {
            // A packet (rtcIntersect8): its valid lanes, eight at a time (marchLaneGroup).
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
        if (self->marchBox(ctx, args->primID, org, ray.tnear, ray.tfar, false, &t) && t < ray.tfar) {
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

    /// Embree's occluded test of a ray or packet in box primID: tfar = −inf when the
    /// march finds a sign change.
    static void occludedCallback(const RTCOccludedFunctionNArguments* args)
    {
        const Impl* self = static_cast<const Impl*>(args->geometryUserPtr);
        VolumeContext& ctx = *reinterpret_cast<VolumeContext::Embree*>(args->context)->self;
        if (ctx.packet) {
            // A packet (rtcOccluded8): its valid lanes, eight at a time (marchLaneGroup).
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
        if (self->marchBox(ctx, args->primID, org, ray.tnear, ray.tfar, true, &t))
            ray.tfar = -std::numeric_limits<float>::infinity();
    }

    /// The Embree device and a scene of one user geometry over the boxes.
    void buildScene()
    {
        device = rtcNewDevice("threads=0");
        if (!device) throwEmbree(nullptr, "rtcNewDevice");
        scene = rtcNewScene(device);
        rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
        rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
        if (!bricks.boxes.empty()) {
            RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
            rtcSetGeometryUserPrimitiveCount(geom, unsigned(bricks.boxes.size()));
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

    /// Sets the Embree ray and the context's form of it for the box callbacks.
    void initRay(VolumeContext& ctx, RTCRay& r, const Ray& ray, float tMin, float tMax) const
    {
        ctx.ray = detail::rayForm(marcher, ray.origin, ray.direction);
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

Accelerator::Accelerator(openvdb::FloatGrid::ConstPtr surface, openvdb::FloatGrid::ConstPtr iterations,
                         LargeBuffer brickMemory)
{
    if (!surface) throw ValueError("render: the volume has no surface grid");
    mImpl = std::make_unique<Impl>(std::move(surface), std::move(iterations), std::move(brickMemory));
    mImpl->buildScene();
}

Accelerator::~Accelerator() = default;

Tracer::Context* Accelerator::newContext() const
{
    auto* ctx = new VolumeContext(mImpl->marcher.accessor());
    rtcInitIntersectContext(&ctx->embree.rtc);
    ctx->embree.self = ctx;
    if (mImpl->iterations) ctx->iterAcc = std::make_unique<Marcher::Accessor>(mImpl->iterations->tree());
    return ctx;
}

bool Accelerator::intersect(Context& base, const Ray& ray, float tMin, float tMax, Hit* hit) const
{
    auto& ctx = static_cast<VolumeContext&>(base);
    if (mImpl->bricks.boxes.empty()) return false;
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
    if (mImpl->bricks.boxes.empty()) {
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
    if (mImpl->bricks.boxes.empty()) return false;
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
    if (mImpl->bricks.boxes.empty()) {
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

std::size_t Accelerator::boxCount() const { return mImpl->bricks.boxes.size(); }

std::size_t Accelerator::filledBoxCount() const { return mImpl->bricks.filledCount(); }

LargeBuffer Accelerator::takeBrickMemory() { return std::move(mImpl->bricks.values); }

bool Accelerator::isOver(const openvdb::FloatGrid::ConstPtr& surface,
                         const openvdb::FloatGrid::ConstPtr& iterations) const
{
    return mImpl->surface == surface && mImpl->iterations == iterations;
}

} // namespace hamilton::render
