#pragma once
/// \file camera.h
/// The camera: a pinhole, or a thin lens of radius `aperture` focused at
/// `focus_distance` (depth of field). Screen-right is forward × up, so a camera at (0, 0, −3.2)
/// looking at the origin with +y up sees world +x on the image's left (docs/DESIGN.md
/// §3.5 "World, camera and handedness"; as in OpenVDB's and Mandelbulber's cameras).

#include "core/params.h"
#include "render/ray.h"

#include <ostream>

namespace hamilton::render {

class Camera {
public:
    /// Validates `params` and builds the camera for a width × height image. Throws
    /// ValueError for non-finite values, fov outside (0, 180) degrees, an up vector
    /// that is zero or parallel to the view direction, position == look_at, a zero
    /// orientation quaternion, or a non-positive image size.
    Camera(const CameraParams& params, int width, int height);

    /// The primary ray through image point (x, y) in pixel units: x ∈ [0, width] to
    /// the right, y ∈ [0, height] downwards; the centre of pixel (i, j) is (i + ½, j + ½).
    Ray ray(double x, double y) const;

    /// The thin-lens ray through image point (x, y) for the lens sample (u1, u2) ∈ [0, 1)²:
    /// from the lens point o + A (dx r + dy u), (dx, dy) the concentric map of the
    /// sample onto the unit disc and A the aperture, towards the point where the pinhole
    /// ray through (x, y) meets the focal plane {q : (q − o)·f = focus distance}. Points
    /// on that plane are sharp; a point at depth z (along f) spreads over a disc of
    /// radius A |z − F| / z on the focal plane (the circle of confusion), A |z − F| / z ·
    /// H / (2 F tan(fov/2)) pixels. Equal to ray(x, y) when the aperture is 0.
    Ray ray(double x, double y, float u1, float u2) const;

    bool hasLens() const { return mAperture > 0; }
    double aperture() const { return mAperture; }           ///< lens radius, world units
    double focusDistance() const { return mFocusDistance; } ///< world units, along forward

    const Vec3d& position() const { return mPosition; }
    const Vec3d& forward() const { return mForward; } ///< unit view direction
    const Vec3d& right() const { return mRight; }     ///< unit screen-right, forward × up
    const Vec3d& up() const { return mUp; }           ///< unit screen-up, right × forward
    /// Angle subtended by one pixel at the image centre, radians.
    double pixelAngle() const { return mPixelAngle; }

private:
    Vec3d mPosition, mForward, mRight, mUp;
    double mTanHalfFov = 0;  ///< tan(vfov / 2)
    double mAspect = 1;      ///< width / height
    int mWidth = 0, mHeight = 0;
    double mPixelAngle = 0;
    double mAperture = 0;       ///< lens radius, world units
    double mFocusDistance = 0;  ///< world units, along forward
};

std::ostream& operator<<(std::ostream& os, const Camera& c);

} // namespace hamilton::render
