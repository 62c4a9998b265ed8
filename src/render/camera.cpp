#include "render/camera.h"

#include "util/error.h"

#include <cmath>
#include <sstream>

namespace hamilton::render {

namespace {

std::string str(const Vec3d& v)
{
    std::ostringstream os;
    os << v;
    return os.str();
}

} // namespace

Camera::Camera(const CameraParams& p, int width, int height) : mWidth(width), mHeight(height)
{
    if (width <= 0 || height <= 0)
        throw ValueError("camera: image size must be positive, got " + std::to_string(width) +
                         "x" + std::to_string(height));
    if (!std::isfinite(p.fov) || p.fov <= 0.0 || p.fov >= 180.0) {
        std::ostringstream os;
        os << "camera.fov: expected a vertical field of view in (0, 180) degrees, got " << p.fov;
        throw ValueError(os.str());
    }
    if (!p.position.isFinite())
        throw ValueError("camera.position: expected finite values, got " + str(p.position));
    mPosition = p.position;

    if (p.hasOrientation) {
        const Quatd& q = p.orientation;
        if (!q.isFinite())
            throw ValueError("camera.orientation: expected finite values");
        const double n = norm(q);
        if (n == 0.0)
            throw ValueError("camera.orientation: the zero quaternion is not a rotation");
        const Quatd u = q / n;
        // The canonical camera looks along +z with +y up; right = forward × up = −x.
        mForward = normalize(rotate(u, Vec3d(0, 0, 1)));
        mUp = normalize(rotate(u, Vec3d(0, 1, 0)));
        mRight = normalize(cross(mForward, mUp));
    } else {
        if (!p.lookAt.isFinite())
            throw ValueError("camera.look_at: expected finite values, got " + str(p.lookAt));
        if (!p.up.isFinite())
            throw ValueError("camera.up: expected finite values, got " + str(p.up));
        const Vec3d view = p.lookAt - p.position;
        const double viewLength = length(view);
        if (viewLength == 0.0)
            throw ValueError("camera: position and look_at coincide at " + str(p.position));
        const double upLength = length(p.up);
        if (upLength == 0.0)
            throw ValueError("camera.up: the zero vector has no direction");
        mForward = view / viewLength;
        const Vec3d r = cross(mForward, p.up / upLength);
        const double rLength = length(r);
        if (rLength < 1e-9)
            throw ValueError("camera.up: " + str(p.up) + " is parallel to the view direction " +
                             str(mForward));
        mRight = r / rLength;
        mUp = cross(mRight, mForward);
    }
    mTanHalfFov = std::tan(0.5 * p.fov * M_PI / 180.0);
    mAspect = double(width) / double(height);
    mPixelAngle = 2.0 * std::atan(mTanHalfFov / double(height));
}

Ray Camera::ray(double x, double y) const
{
    const double u = (2.0 * x / mWidth - 1.0) * mTanHalfFov * mAspect;
    const double v = (1.0 - 2.0 * y / mHeight) * mTanHalfFov;
    const Vec3d d = normalize(mForward + mRight * u + mUp * v);
    return Ray{Vec3f(mPosition), Vec3f(d)};
}

std::ostream& operator<<(std::ostream& os, const Camera& c)
{
    return os << "Camera(position " << c.position() << ", forward " << c.forward() << ", right "
              << c.right() << ", up " << c.up() << ')';
}

} // namespace hamilton::render
