#include "render/accelerator.h"

#include "core/error.h"
#include "fractal/parallel.h"

#include <embree3/rtcore.h>
#include <x86intrin.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace hamilton::render {

namespace {

/// One box of the scene: world bounds (float).
struct Box {
    float lo[3];
    float hi[3];
};

using IterAccessor = openvdb::tree::ValueAccessor<const openvdb::FloatTree>;

/// Per-thread state: the Embree context first (the callbacks cast it back), then
/// the accessor and the ray's index-space form.
struct VolumeContext final : Tracer::Context {
    struct Embree {
        RTCIntersectContext rtc;
        VolumeContext* self;
    } embree;
    Marcher::Accessor acc;
    std::unique_ptr<IterAccessor> iterAcc;
    explicit VolumeContext(Marcher::Accessor a) : acc(std::move(a)) {}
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

    /// Clips the ray to the box: [t0, t1] ∩ [tnear, tfar]; false when empty.
    static bool clip(const Box& b, const float org[3], const float dir[3], float tnear,
                     float tfar, float* t0, float* t1)
    {
        float lo = tnear, hi = tfar;
        for (int a = 0; a < 3; ++a) {
            const float inv = 1.0f / dir[a]; // ±inf for an axis-parallel ray: the slab test still holds
            float ta = (b.lo[a] - org[a]) * inv, tb = (b.hi[a] - org[a]) * inv;
            if (ta > tb) std::swap(ta, tb);
            lo = std::max(lo, ta);
            hi = std::min(hi, tb);
        }
        *t0 = lo;
        *t1 = hi;
        return lo <= hi;
    }

    bool marchBox(VolumeContext& ctx, unsigned primID, const float org[3], const float dir[3],
                  float tnear, float tfar, float* tHit) const
    {
        float t0, t1;
        if (!clip(boxes[primID], org, dir, tnear, tfar, &t0, &t1)) return false;
        const unsigned long long c0 = ctx.counters.timing ? __rdtsc() : 0;
        const Vec3f o = marcher.indexFromWorld(Vec3f(org[0], org[1], org[2]));
        const float inv = 1.0f / marcher.voxelSize();
        const Vec3f d(dir[0] * inv, dir[1] * inv, dir[2] * inv);
        const bool hit = marcher.march(ctx.acc, o, d, t0, t1, tHit);
        if (ctx.counters.timing) ctx.counters.marchCycles += __rdtsc() - c0;
        return hit;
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
        if (!args->valid[0]) return;
        const Impl* self = static_cast<const Impl*>(args->geometryUserPtr);
        VolumeContext& ctx = *reinterpret_cast<VolumeContext::Embree*>(args->context)->self;
        RTCRayHit* rh = reinterpret_cast<RTCRayHit*>(args->rayhit); // N == 1 (rtcIntersect1)
        RTCRay& ray = rh->ray;
        const float org[3] = {ray.org_x, ray.org_y, ray.org_z};
        const float dir[3] = {ray.dir_x, ray.dir_y, ray.dir_z};
        float t;
        if (self->marchBox(ctx, args->primID, org, dir, ray.tnear, ray.tfar, &t) && t < ray.tfar) {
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
        if (!args->valid[0]) return;
        const Impl* self = static_cast<const Impl*>(args->geometryUserPtr);
        VolumeContext& ctx = *reinterpret_cast<VolumeContext::Embree*>(args->context)->self;
        RTCRay& ray = *reinterpret_cast<RTCRay*>(args->ray);
        const float org[3] = {ray.org_x, ray.org_y, ray.org_z};
        const float dir[3] = {ray.dir_x, ray.dir_y, ray.dir_z};
        float t;
        if (self->marchBox(ctx, args->primID, org, dir, ray.tnear, ray.tfar, &t))
            ray.tfar = -std::numeric_limits<float>::infinity();
    }

    void collectBoxes()
    {
        const openvdb::math::Transform& xform = surface->transform();
        auto addBox = [&](const openvdb::CoordBBox& bbox) {
            // Footprint of the voxels: index bounds ± ½ voxel, to world.
            const openvdb::Vec3d lo = xform.indexToWorld(bbox.min().asVec3d() - openvdb::Vec3d(0.5));
            const openvdb::Vec3d hi = xform.indexToWorld(bbox.max().asVec3d() + openvdb::Vec3d(0.5));
            Box b;
            for (int a = 0; a < 3; ++a) {
                b.lo[a] = float(std::min(lo[a], hi[a]));
                b.hi[a] = float(std::max(lo[a], hi[a]));
            }
            boxes.push_back(b);
        };
        const openvdb::FloatTree& tree = surface->tree();
        boxes.reserve(tree.leafCount());
        for (auto leaf = tree.cbeginLeaf(); leaf; ++leaf)
            if (!leaf->isEmpty()) addBox(leaf->getNodeBoundingBox());
        // Active tiles (rare in a narrow band; a box each).
        auto it = tree.cbeginValueOn();
        it.setMaxDepth(openvdb::FloatTree::ValueOnCIter::LEAF_DEPTH - 1); // tiles only
        for (; it; ++it)
            if (it.isTileValue()) {
                openvdb::CoordBBox bbox;
                it.getBoundingBox(bbox);
                addBox(bbox);
            }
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

    static void initRay(RTCRay& r, const Ray& ray, float tMin, float tMax)
    {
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
    Impl::initRay(rh.ray, ray, tMin, tMax);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(mImpl->scene, &ctx.embree.rtc, &rh);
    bool found = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
    if (found) {
        const unsigned long long c1 = ctx.counters.timing ? __rdtsc() : 0;
        const Marcher& m = mImpl->marcher;
        hit->t = rh.ray.tfar;
        hit->position = ray.at(hit->t);
        const Vec3f index = m.indexFromWorld(hit->position);
        hit->normal = m.normal(ctx.acc, index);
        hit->iterations = ctx.iterAcc ? Marcher::trilinearOf(*ctx.iterAcc, index.x, index.y, index.z)
                                      : 0.0f;
        if (ctx.counters.timing) ctx.counters.marchCycles += __rdtsc() - c1;
    }
    if (ctx.counters.timing) ctx.counters.traceCycles += __rdtsc() - c0;
    return found;
}

bool Accelerator::isOccluded(Context& base, const Ray& ray, float tMin, float tMax) const
{
    auto& ctx = static_cast<VolumeContext&>(base);
    if (mImpl->boxes.empty()) return false;
    const unsigned long long c0 = ctx.counters.timing ? __rdtsc() : 0;
    RTCRay r;
    Impl::initRay(r, ray, tMin, tMax);
    rtcOccluded1(mImpl->scene, &ctx.embree.rtc, &r);
    if (ctx.counters.timing) ctx.counters.traceCycles += __rdtsc() - c0;
    return r.tfar < 0.0f;
}

bool Accelerator::isInside(Context& base, const Vec3f& p) const
{
    auto& ctx = static_cast<VolumeContext&>(base);
    return mImpl->marcher.sample(ctx.acc, mImpl->marcher.indexFromWorld(p)) < 0.0f;
}

float Accelerator::voxelSize() const { return mImpl->marcher.voxelSize(); }

std::size_t Accelerator::boxCount() const { return mImpl->boxes.size(); }

} // namespace hamilton::render
