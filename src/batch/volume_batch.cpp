/// \file volume_batch.cpp
/// volumeBatch (batch.h): the volume product of the frame loop, each frame's
/// grids written as one OpenVDB file.

#include "batch/batch.h"

#include "batch/frame_loop.h"
#include "fractal/volume.h"
#include "util/frames.h"

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace hamilton::batch {

namespace {

class VolumeProduct final : public FrameProduct {
public:
    explicit VolumeProduct(std::string output) : mOutput(std::move(output)) {}

    const char* stage() const override { return "volume"; }
    const char* doneWord() const override { return "built"; }
    const char* label() const override { return "volume: "; }

    std::vector<OutputFile> outputs(const FrameParams& params) const override
    {
        return {{pathOf(params), OutputKind::Volume}};
    }
    bool isComplete(const FrameParams& params) const override
    {
        return isVolumeFileComplete(pathOf(params), volumeFileGrids(params));
    }

    std::optional<fractal::BuildOptions> volumeFor(const FrameParams& params) const override
    {
        // The grids output.grids names (by default every grid Blender's import reads)
        // and no other: the build skips the rest.
        fractal::BuildOptions build;
        build.buildDensity = params.output.hasGrid(VdbGrid::Density);
        build.buildIterations = params.output.hasGrid(VdbGrid::Iterations);
        if (params.output.hasGrid(VdbGrid::OrbitTrap))
            build.orbitTrap = fractal::orbitTrapFor(params.material); // the orbit_trap grid, when colored by it
        return build;
    }

    std::function<void()> make(const FrameParams& params, const fractal::Volume* volume,
                               MakeContext& context) override
    {
        const std::string path = pathOf(params);
        const double before = context.writeTime.seconds;
        context.writeTime.measure([&] {
            fractal::writeVdb(path, *volume, {params.fractal, params.volume, params.frame}, params.output.grids);
        });
        // The file's size as written (what a user sees in `ls`), the grids' memory beside it.
        std::error_code ec;
        const double fileMiB = double(std::filesystem::file_size(path, ec)) / double(1 << 20);
        char line[512];
        std::snprintf(line, sizeof line,
                      "hamilton: volume: frame %d: %zu active voxels, build %.2f s, write %.2f s, %.1f MiB file "
                      "(%.1f MiB in memory) -> %s\n",
                      params.frame, volume->stats.activeVoxels, context.buildSeconds,
                      context.writeTime.seconds - before, ec ? 0.0 : fileMiB,
                      double(volume->stats.memoryBytes) / double(1 << 20), path.c_str());
        mLine = line;
        return {};
    }

    void report(int frame, std::ostream& log) override
    {
        (void)frame;
        log << mLine;
    }

private:
    std::string pathOf(const FrameParams& params) const
    {
        return std::filesystem::path(expandFramePattern(mOutput, params.frame)).lexically_normal().string();
    }

    std::string mOutput;
    std::string mLine; ///< the last frame's line
};

} // namespace

BatchSummary volumeBatch(const Scene& scene, const std::string& output, bool half, const BatchOptions& options)
{
    Scene stored = scene;
    if (half) stored.base.volume.halfFloat = true;
    VolumeProduct product(output);
    return runFrames(stored, product, options);
}

} // namespace hamilton::batch
