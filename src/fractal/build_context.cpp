// From parameters to a build (see volume.h): validation, the index box, and the
// context and leaf lattice the builder's passes share (build_context.h).

#include "fractal/build_context.h"

#include "core/convention.h"

#include "util/error.h"
#include "util/format.h"

#include <cmath>
#include <sstream>

namespace hamilton::fractal {

namespace {

int floorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

} // namespace

void validate(const FractalParams& f, const VolumeParams& v)
{
    if (!std::isfinite(v.voxelSize) || v.voxelSize <= 0)
        throw ValueError("volume: voxel_size must be a positive number of world units, got " +
                         formatNumber(v.voxelSize, 6));
    if (!v.boundsMin.isFinite() || !v.boundsMax.isFinite())
        throw ValueError("volume: bounds must be finite");
    for (int i = 0; i < 3; ++i)
        if (!(v.boundsMax[i] > v.boundsMin[i])) {
            std::ostringstream os;
            os << "volume: bounds are empty: min " << v.boundsMin << " is not below max " << v.boundsMax
               << " on every axis";
            throw ValueError(os.str());
        }
    if (v.band < 1)
        throw ValueError("volume: band must be at least 1 voxel, got " + std::to_string(v.band));
    if (!f.c.isFinite()) {
        std::ostringstream os;
        os << "fractal: c must be finite, got " << f.c;
        throw ValueError(os.str());
    }
    if (!std::isfinite(f.slice))
        throw ValueError("fractal: slice must be finite, got " + formatNumber(f.slice, 6));
    if (f.maxIterations < 1)
        throw ValueError("fractal: max_iterations must be at least 1, got " +
                         std::to_string(f.maxIterations));
    if (!std::isfinite(f.bailout) || f.bailout <= 1)
        throw ValueError("fractal: bailout must be a number above 1, got " + formatNumber(f.bailout, 6));
    if (const auto p = conventionProblem(f, &v)) throw ValueError(p->key + ": " + p->message);
    if (!std::isfinite(f.epsilon))
        throw ValueError("fractal: epsilon must be finite, got " + formatNumber(f.epsilon, 6));
    if (!f.sliceLeft.isFinite() || !f.sliceRight.isFinite() || f.sliceLeft.isZero() ||
        f.sliceRight.isZero())
        throw ValueError("fractal: the slice rotation needs two finite, non-zero quaternions");
    const openvdb::CoordBBox box = indexBoundsFor(v);
    if (box.empty())
        throw ValueError("volume: the bounds hold no voxel centre at voxel_size " +
                         formatNumber(v.voxelSize, 6));
}

openvdb::CoordBBox indexBoundsFor(const VolumeParams& v)
{
    // Voxel i covers the centre i·h; take the centres in [min, max) with a tolerance
    // of 1e-9 voxels so that bounds on the lattice are not lost to rounding.
    openvdb::Coord lo, hi;
    for (int i = 0; i < 3; ++i) {
        const double a = std::ceil(v.boundsMin[i] / v.voxelSize - 1e-9);
        const double b = std::ceil(v.boundsMax[i] / v.voxelSize - 1e-9) - 1;
        const double limit = double(1 << 30);
        if (!(std::fabs(a) < limit && std::fabs(b) < limit))
            throw ValueError("volume: the bounds span too many voxels at voxel_size " +
                             formatNumber(v.voxelSize, 6));
        lo[i] = int(a);
        hi[i] = int(b);
    }
    return openvdb::CoordBBox(lo, hi);
}

namespace detail {

BuildContext makeContext(const FractalParams& fractal, const VolumeParams& volume)
{
    BuildContext ctx;
    ctx.fractal = fractal;
    ctx.kernelF = KernelParams<float>::make(fractal);
    ctx.kernelD = KernelParams<double>::make(fractal);
    ctx.useDouble = needsDouble(fractal);
    ctx.h = volume.voxelSize;
    ctx.epsilon = fractal.surface == SurfaceMode::Escape ? 0.0 : fractal.epsilonFor(volume.voxelSize);
    ctx.epsilonF = float(ctx.epsilon);
    ctx.band = volume.band * volume.voxelSize;
    ctx.bandF = float(ctx.band);
    ctx.box = indexBoundsFor(volume);
    return ctx;
}

LeafLattice::LeafLattice(const openvdb::CoordBBox& box)
{
    const openvdb::Coord lo = box.min(), hi = box.max();
    origin = openvdb::Coord(floorDiv(lo.x(), 8) * 8, floorDiv(lo.y(), 8) * 8, floorDiv(lo.z(), 8) * 8);
    nx = floorDiv(hi.x(), 8) - origin.x() / 8 + 1;
    ny = floorDiv(hi.y(), 8) - origin.y() / 8 + 1;
    nz = floorDiv(hi.z(), 8) - origin.z() / 8 + 1;
    state.assign(size_t(nx) * ny * nz, Culled);
}

} // namespace detail

} // namespace hamilton::fractal
