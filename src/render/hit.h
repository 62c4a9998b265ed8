#pragma once
/// \file hit.h
/// The hit record of a ray that the box march (brick_march.h) stopped in a box:
/// position, the normal from the gradient of the trilinear field, and the
/// `iterations` value for the color. Internal to src/render.
///
/// The `iterations` value is the trilinear gather of the cell's eight corners. The
/// builder stores the kernel's value on every evaluated voxel of a leaf, active or
/// not (fractal/volume.h), so a corner just outside the band or clamped inside adds
/// its own smooth count, not the background 0; with the interior count N + 1 (the
/// limit at ∂K_N, fractal/julia.h) the gathered field is continuous across ∂K_N.

#include "render/brick.h"
#include "render/marcher.h"
#include "render/ray.h"

namespace hamilton::render::detail {

/// The hit record of `ray`, which hit box `primID` of `bricks` at distance t (world
/// units): position, normal (central differences in the brick, or through the tree
/// behind `acc` at its edges) and iteration count (0 when `iterAcc`, an accessor of
/// the `iterations` tree that `bricks` was built with, is null).
void finishHit(const BrickSet& bricks, const Marcher& marcher, Marcher::Accessor& acc, Marcher::Accessor* iterAcc,
               const Ray& ray, float t, unsigned primID, Hit* hit);

} // namespace hamilton::render::detail
