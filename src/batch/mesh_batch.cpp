/// \file mesh_batch.cpp
/// meshBatch (batch.h): the mesh product of the frame loop, each frame's
/// `surface` level set meshed (mesh/mesh.h) and written (mesh/mesh_io.h).

#include "batch/batch.h"

#include "batch/frame_loop.h"
#include "fractal/volume.h"
#include "hamilton/version.h"
#include "image/image_io.h"
#include "render/color.h"
#include "util/parallel.h"
#include "mesh/mesh.h"
#include "mesh/mesh_io.h"
#include "util/format.h"
#include "util/frames.h"
#include "util/hash.h"
#include "util/interrupt.h"
#include "util/progress.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace hamilton::batch {

namespace {

class MeshProduct final : public FrameProduct {
public:
    MeshProduct(const Scene& scene, const MeshBatchSettings& settings, const BatchOptions& options)
        : mSettings(settings)
    {
        const mesh::MeshFormat format = mesh::meshFormatFor(settings.output);
        // PLY and OBJ carry the render's colors per vertex (STL has none); the palette
        // reads the iterations, which only PLY also stores.
        mColors = format != mesh::MeshFormat::Stl;
        mSettings.mesh.iterations = mColors;
        // The tag names the scene (file + --set) and everything that changes the mesh,
        // so --resume never keeps a mesh made with other settings.
        const mesh::MeshOptions& m = mSettings.mesh;
        const std::string hash = options.sceneHash.empty() ? sceneHash(scene) : options.sceneHash;
        mId = hex16(fnv1a(hash + " adaptivity=" + formatNumber(m.adaptivity) + " scale=" + formatNumber(m.scale) +
                          " size_mm=" + formatNumber(m.fitSize) + " normals=" + std::to_string(int(m.normals)) +
                          " colors=" + std::to_string(int(mColors))));
    }

    const char* stage() const override { return "mesh"; }
    const char* doneWord() const override { return "meshed"; }
    const char* label() const override { return "mesh: "; }

    std::vector<OutputFile> outputs(const FrameParams& params) const override
    {
        return {{pathOf(params), OutputKind::Mesh}};
    }
    bool isComplete(const FrameParams& params) const override
    {
        return mesh::isMeshFileComplete(pathOf(params), tagOf(params));
    }

    std::optional<fractal::BuildOptions> volumeFor(const FrameParams& params) const override
    {
        (void)params;
        fractal::BuildOptions build;
        build.buildDensity = false;
        build.buildIterations = mSettings.mesh.iterations;
        return build;
    }

    std::function<void()> make(const FrameParams& params, const fractal::Volume* volume,
                               MakeContext& context) override
    {
        checkInterrupt(&context.interrupter);
        const auto start = std::chrono::steady_clock::now();
        auto made = std::make_shared<mesh::Mesh>(mesh::meshVolume(*volume, mSettings.mesh));
        if (mColors) colorPoints(params, *volume, *made);
        std::shared_ptr<const mesh::Mesh> m = std::move(made);
        mFrame = Done{params.frame, pathOf(params), m, context.buildSeconds, secondsSince(start), 0};
        checkInterrupt(&context.interrupter);
        return [this, m, tag = tagOf(params)] {
            const auto writeStart = std::chrono::steady_clock::now();
            mesh::writeMesh(mFrame.path, *m, tag);
            mFrame.writeSeconds = secondsSince(writeStart);
        };
    }

    void report(int frame, std::ostream& log) override
    {
        (void)frame;
        const mesh::Mesh& m = *mFrame.mesh;
        std::error_code ec;
        const double mib = double(std::filesystem::file_size(mFrame.path, ec)) / double(1 << 20);
        const std::string scale =
            mSettings.mesh.fitSize > 0 ? ", " + formatNumber(m.scale, 6) + " mm per world unit" : "";
        char line[512];
        std::snprintf(line, sizeof line,
                      "hamilton: mesh: frame %d: %zu points, %zu triangles, %zu quads%s; build %.2f s, "
                      "mesh %.2f s, write %.2f s, %.1f MiB -> %s\n",
                      mFrame.frame, m.points.size(), m.triangles.size(), m.quads.size(), scale.c_str(),
                      mFrame.buildSeconds, mFrame.meshSeconds, mFrame.writeSeconds, mib, mFrame.path.c_str());
        log << line;
        if (mSettings.check) {
            const mesh::MeshStats s = mesh::meshStats(m);
            log << "hamilton: mesh: frame " << mFrame.frame << ": "
                << (s.isWatertight() ? "watertight" : "NOT watertight") << ": " << s << "\n";
        }
        mFrame.mesh.reset();
    }

private:
    /// Each point's albedo as the render colors a hit there (render/color.h: the
    /// material's color mode and palette over the volume's range), sRGB in 8 bits.
    static void colorPoints(const FrameParams& params, const fractal::Volume& volume, mesh::Mesh& m)
    {
        const render::Coloring coloring(render::withVolumeRanges(params, &volume));
        m.colors.resize(m.points.size());
        const float toWorld = float(1.0 / m.scale);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m.points.size(), 4096),
                          [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                render::Hit hit;
                hit.position = m.points[i] * toWorld;
                hit.iterations = m.iterations.empty() ? 0.0f : m.iterations[i];
                const Vec3f a = coloring.albedoAt(hit);
                const auto byte = [](float v) { return uint8_t(std::lround(255.0f * image::srgbEncode(v))); };
                m.colors[i] = {byte(a.x), byte(a.y), byte(a.z)};
            }
        });
    }

    std::string pathOf(const FrameParams& params) const
    {
        return std::filesystem::path(expandFramePattern(mSettings.output, params.frame)).lexically_normal().string();
    }
    std::string tagOf(const FrameParams& params) const
    {
        return "hamilton " + std::string(kVersion) + " mesh " + mId + " frame " + std::to_string(params.frame) +
               (mSettings.mesh.fitSize > 0 ? " mm" : "");
    }

    /// The frame last made, for its line.
    struct Done {
        int frame = 0;
        std::string path;
        std::shared_ptr<const mesh::Mesh> mesh;
        double buildSeconds = 0, meshSeconds = 0, writeSeconds = 0;
    };

    MeshBatchSettings mSettings;
    bool mColors = false; ///< PLY and OBJ: colors per vertex
    std::string mId;
    Done mFrame;
};

} // namespace

BatchSummary meshBatch(const Scene& scene, const MeshBatchSettings& settings, const BatchOptions& options)
{
    MeshProduct product(scene, settings, options);
    return runFrames(scene, product, options);
}

} // namespace hamilton::batch
