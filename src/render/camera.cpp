#include "render/camera.h"

#include "core/validate.h"

#include "util/error.h"
#include "render/sampling.h"

#include <cmath>

namespace hamilton::render {

Camera::Camera(const CameraParams& p, int width, int height) : mWidth(width), mHeight(height)
{
    if (width <= 0 || height <= 0)
        throw ValueError("camera: image size must be positive, got " + std::to_string(width) +
                         "x" + std::to_string(height));
    // Every check of the parameters together lives in core/validate.h, shared
    // with the scene loader (so `hamilton check` refuses what render refuses).
    if (const std::optional<Problem> problem = cameraProblem(p)) throw ValueError(problem->message);
    mPosition = p.position;

    if (p.hasOrientation) {
        const Quatd& q = p.orientation;
        const double n = norm(q);
        const Quatd u = q / n;
        // The canonical camera looks along +z with +y up; right = forward × up = −x.
        mForward = normalize(rotate(u, Vec3d(0, 0, 1)));
        mUp = normalize(rotate(u, Vec3d(0, 1, 0)));
        mRight = normalize(cross(mForward, mUp));
    } else {
        const Vec3d view = p.lookAt - p.position;
        const double viewLength = length(view);
        const double upLength = length(p.up);
        mForward = view / viewLength;
        const Vec3d r = cross(mForward, p.up / upLength);
        const double rLength = length(r);
        mRight = r / rLength;
        mUp = cross(mRight, mForward);
    }
    mTanHalfFov = std::tan(0.5 * p.fov * M_PI / 180.0);
    mAspect = double(width) / double(height);
    mPixelAngle = 2.0 * std::atan(mTanHalfFov / double(height));
    if (!(std::isfinite(p.aperture) && p.aperture >= 0))
        throw ValueError("camera.aperture: expected a lens radius ≥ 0, got " + std::to_string(p.aperture));
    if (!(std::isfinite(p.focusDistance) && p.focusDistance >= 0))
        throw ValueError("camera.focus_distance: expected a distance ≥ 0, got " + std::to_string(p.focusDistance));
    mAperture = p.aperture;
    mFocusDistance = p.focusDistance > 0 ? p.focusDistance : length(p.lookAt - p.position);
    if (mAperture > 0 && !(mFocusDistance > 0))
        throw ValueError("camera.focus_distance: a lens (aperture > 0) needs a focus distance > 0; "
                         "look_at is at the camera position");
}

Ray Camera::ray(double x, double y) const
{
    const double u = (2.0 * x / mWidth - 1.0) * mTanHalfFov * mAspect;
    const double v = (1.0 - 2.0 * y / mHeight) * mTanHalfFov;
    const Vec3d d = normalize(mForward + mRight * u + mUp * v);
    return Ray{Vec3f(mPosition), Vec3f(d)};
}

Ray Camera::ray(double x, double y, float u1, float u2) const
{
    if (!(mAperture > 0)) return ray(x, y);
    const double u = (2.0 * x / mWidth - 1.0) * mTanHalfFov * mAspect;
    const double v = (1.0 - 2.0 * y / mHeight) * mTanHalfFov;
    // f + u r + v u has unit length along f: the focal plane is at F along it.
    const Vec3d focus = mPosition + (mForward + mRight * u + mUp * v) * mFocusDistance;
    float dx, dy;
    concentricDisc(u1, u2, &dx, &dy);
    const Vec3d lens = mPosition + (mRight * double(dx) + mUp * double(dy)) * mAperture;
    return Ray{Vec3f(lens), Vec3f(normalize(focus - lens))};
}

std::ostream& operator<<(std::ostream& os, const Camera& c)
{
    return os << "Camera(position " << c.position() << ", forward " << c.forward() << ", right "
              << c.right() << ", up " << c.up() << ')';
}

} // namespace hamilton::render
