// The memory guard of the volume builder (volume.h, memory_guard.h).
//
// Before building, a probe evaluates v on a 32-per-axis lattice (kProbeSamples)
// of spacing H over the bounds; the samples with |v − ε| < H/2 lie in a shell of
// thickness ≈ H around the surface, so the area is A ≈ count · H². A surface of
// area A in leaves of side a = 8h touches about A (t + 1.5 a) / a³ leaves (t: band
// thickness; 1.5 a: mean width of a cube); each leaf costs about 2.1 KB per grid,
// for three grids plus the fog conversion's copy, plus internal nodes. A fractal's
// area grows as h shrinks (finer ε), so the estimate is multiplied by
// kAreaSafety = 1.5. While building, the number of leaves is also counted against the
// limit, so an underestimate still stops with ResourceError before memory runs out.

#include "fractal/memory_guard.h"
#include "util/memory.h"

#include "fractal/build_context.h"
#include "fractal/julia_batch.h"
#include "util/error.h"
#include "util/format.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hamilton::fractal {

namespace {

constexpr double kAreaSafety = 1.5; ///< memory estimate: fractal area growth
constexpr int kProbeSamples = 32;   ///< memory probe: samples along the longest axis

} // namespace

size_t memoryLimitBytes(const VolumeParams& volume)
{
    if (volume.memoryLimitGiB > 0) return size_t(volume.memoryLimitGiB * double(1ull << 30));
    return defaultMemoryLimitBytes();
}

size_t estimateVolumeBytes(const FractalParams& fractal, const VolumeParams& volume)
{
    validate(fractal, volume);
    const detail::BuildContext ctx = detail::makeContext(fractal, volume);
    const Vec3d extent = volume.boundsMax - volume.boundsMin;
    const double H = std::max(extent.x, std::max(extent.y, extent.z)) / kProbeSamples;
    int n[3];
    for (int i = 0; i < 3; ++i) n[i] = std::max(1, int(std::ceil(extent[i] / H)));
    const size_t total = size_t(n[0]) * n[1] * n[2];
    const double shell = 0.5 * std::max(H, ctx.band);
    size_t count = 0;
    BatchPoints<double> in;
    BatchResult<double> res;
    for (size_t base = 0; base < total; base += kBatchSize) {
        const int m = int(std::min<size_t>(kBatchSize, total - base));
        for (int l = 0; l < kBatchSize; ++l) {
            const size_t idx = base + size_t(std::min(l, m - 1));
            const size_t i = idx / (size_t(n[1]) * n[2]), j = (idx / n[2]) % n[1], k = idx % n[2];
            in.x[l] = volume.boundsMin.x + (double(i) + 0.5) * H;
            in.y[l] = volume.boundsMin.y + (double(j) + 0.5) * H;
            in.z[l] = volume.boundsMin.z + (double(k) + 0.5) * H;
        }
        evaluateBatch(ctx.kernelD, in, res);
        for (int l = 0; l < m; ++l)
            if (std::fabs(res.distance[l] - ctx.epsilon) < shell) ++count;
    }
    const double area = kAreaSafety * std::max(1.0, double(count)) * H * H * (H / (2 * shell));
    const double a = 8 * ctx.h;
    const double thickness = (2.0 * volume.band + 1.0) * ctx.h;
    const double leaves = area * (thickness + 1.5 * a) / (a * a * a);
    // Three grids plus the fog conversion's copy; internal nodes (16³ children of
    // 8-byte entries per 128³ region) in proportion.
    const double bytesPerLeaf = 4.0 * (detail::kLeafBytes + 2 * sizeof(void*));
    const double nodes = area * (thickness + 1.5 * 16 * a) / std::pow(16 * a, 3);
    const double bytes = leaves * bytesPerLeaf + 3.0 * nodes * (4096.0 * 12.0);
    return size_t(std::min(bytes, 1e19));
}

namespace detail {

size_t checkMemoryEstimate(const FractalParams& fractal, const VolumeParams& volume, size_t limitBytes)
{
    const size_t estimate = estimateVolumeBytes(fractal, volume);
    if (estimate > limitBytes)
        throw ResourceError("volume: the build needs an estimated " + formatBytes(double(estimate)) +
                            ", above the memory limit of " + formatBytes(double(limitBytes)) +
                            " (volume.memory_limit; default half the physical memory)");
    return estimate;
}

size_t leafBudget(size_t limitBytes, const BuildOptions& options)
{
    if (!options.checkMemory) return std::numeric_limits<size_t>::max();
    const double perLeaf = (options.buildIterations ? 2.0 : 1.0) * (options.buildDensity ? 2.0 : 1.0) *
                           double(kLeafBytes + 2 * sizeof(void*));
    return size_t(double(limitBytes) / perLeaf);
}

} // namespace detail

} // namespace hamilton::fractal
