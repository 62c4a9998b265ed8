#include "render/marcher.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>

namespace hamilton::render {

namespace {
constexpr float kSafety = 0.9f;        ///< κ: fraction of s stepped
constexpr float kMinStep = 0.5f;       ///< voxels
constexpr float kBracket = 0.01f;      ///< voxels: root bracket width to stop at
constexpr float kResidual = 0.005f;    ///< voxels: |s| to stop at
constexpr int kMaxRefine = 24;
} // namespace

Marcher::Marcher(const GridType& surface) : mGrid(&surface)
{
    const openvdb::math::Transform& xform = surface.transform();
    if (!xform.isLinear() || !xform.hasUniformScale())
        throw ValueError("render: the surface grid '" + surface.getName() +
                         "' needs a uniform linear transform");
    const openvdb::Vec3d o = xform.indexToWorld(openvdb::Vec3d(0, 0, 0));
    mOrigin = Vec3f(float(o.x()), float(o.y()), float(o.z()));
    mVoxelSize = float(xform.voxelSize()[0]);
    mInvVoxel = 1.0f / mVoxelSize;
}

bool Marcher::march(Accessor& acc, const Vec3f& o, const Vec3f& d, float t0, float t1,
                    float* tHit) const
{
    float t = t0;
    float s = sample(acc, o + d * t);
    if (s <= 0.0f) {
        *tHit = t;
        return true;
    }
    const float minStep = kMinStep * mVoxelSize;
    while (t < t1) {
        const float tn = std::min(t + std::max(kSafety * s, minStep), t1);
        const float sn = sample(acc, o + d * tn);
        if (sn <= 0.0f) {
            *tHit = refine(acc, o, d, t, s, tn, sn);
            return true;
        }
        t = tn;
        s = sn;
    }
    return false;
}

float Marcher::refine(Accessor& acc, const Vec3f& o, const Vec3f& d, float a, float fa, float b,
                      float fb) const
{
    // Invariant: fa > 0 ≥ fb. Illinois: halve the retained end's value when the same
    // end is kept twice, which makes false position superlinear.
    const float bracket = kBracket * mVoxelSize;
    const float residual = kResidual * mVoxelSize;
    int side = 0;
    for (int i = 0; i < kMaxRefine && b - a > bracket; ++i) {
        float m = b - fb * (b - a) / (fb - fa);
        if (!(m > a && m < b)) m = 0.5f * (a + b);
        const float fm = sample(acc, o + d * m);
        if (std::fabs(fm) < residual) return m;
        if (fm <= 0.0f) {
            b = m;
            fb = fm;
            if (side == -1) fa *= 0.5f;
            side = -1;
        } else {
            a = m;
            fa = fm;
            if (side == 1) fb *= 0.5f;
            side = 1;
        }
    }
    return fa - fb > 0.0f ? b - fb * (b - a) / (fb - fa) : b;
}

Vec3f Marcher::normal(Accessor& acc, const Vec3f& p) const
{
    constexpr float h = 0.5f;
    const Vec3f g(trilinear(acc, p.x + h, p.y, p.z) - trilinear(acc, p.x - h, p.y, p.z),
                  trilinear(acc, p.x, p.y + h, p.z) - trilinear(acc, p.x, p.y - h, p.z),
                  trilinear(acc, p.x, p.y, p.z + h) - trilinear(acc, p.x, p.y, p.z - h));
    const float len = length(g);
    return len > 0.0f ? g / len : Vec3f(0, 0, 1);
}

} // namespace hamilton::render
