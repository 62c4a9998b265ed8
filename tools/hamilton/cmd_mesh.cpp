// hamilton mesh SCENE --output PATTERN.{ply,obj,stl} [--frame N | --frames LIST] [--adaptivity A]
//                     [--scale S | --size-mm L] [--normals] [--check] [--set key=value]... [--resume]
//                     [--threads N]
// Meshes the `surface` level set of each frame (fractal/volume.h builds it, mesh/mesh.h
// meshes it, mesh/mesh_io.h writes it).

#include "commands.h"

#include "core/scene.h"
#include "core/validate.h"
#include "fractal/volume.h"
#include "hamilton/version.h"
#include "mesh/mesh.h"
#include "mesh/mesh_io.h"
#include "util/atomic_file.h"
#include "util/format.h"
#include "util/frames.h"
#include "util/hash.h"
#include "util/interrupt.h"
#include "util/parallel.h"
#include "util/progress.h"

#include "arguments.h"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <unistd.h>

namespace hamilton::cli {

namespace {

using Clock = std::chrono::steady_clock;


} // namespace

int runMesh(int argc, char** argv)
{
    std::string scenePath, output, frameList;
    std::vector<std::string> overrides;
    int frame = 1, threads = 0;
    double adaptivity = 0, scale = 1, sizeMm = 0;
    bool normals = false, resume = false, check = false;
    CLI::App app(
        "Mesh the 'surface' level set of each frame (its zero crossing, OpenVDB's volumeToMesh) and write "
        "PLY (binary little-endian; quads and triangles; x y z, nx ny nz with --normals, and the smooth escape "
        "count as the float property 'iterations'), OBJ (text; quads and triangles) or STL (binary; "
        "triangles, each quad split along its shorter diagonal), chosen by the extension. Coordinates are "
        "world units times --scale; --size-mm L scales the largest extent of the mesh to L and says "
        "millimetres in the file (STL itself has no units: slicers read its numbers as millimetres). Faces "
        "point out; the mesh is meant to be closed (a set cut by the volume's bounds is capped half a voxel "
        "beyond them), and --check says whether it is. Without --frame or --frames: frame 1.",
        "hamilton mesh");
    app.add_option("SCENE", scenePath, "the scene file (TOML)")->required();
    app.add_option("--output", output,
                   "mesh file or frame pattern (# per digit or %04d), relative to the working directory; "
                   ".ply, .obj or .stl")
        ->required();
    CLI::Option* frameOption = app.add_option("--frame", frame, "the frame to mesh (default 1)");
    app.add_option("--frames", frameList, "frame list: 5, 1-120x2, 1-10,20-30 (a mesh per frame)")
        ->excludes(frameOption);
    app.add_option("--adaptivity", adaptivity,
                   "0 (default): uniform quads, one per voxel edge crossing; up to 1: merge flat regions "
                   "into fewer, larger polygons");
    CLI::Option* scaleOption = app.add_option("--scale", scale, "output units per world unit (default 1)");
    app.add_option("--size-mm", sizeMm, "scale so the mesh's largest extent is this many millimetres (3D printing)")
        ->excludes(scaleOption);
    app.add_flag("--normals", normals, "write per-vertex normals (the level set's gradient, pointing out)");
    app.add_flag("--check", check,
                 "count the mesh's edges and report boundary, non-manifold and misoriented ones and the "
                 "enclosed volume");
    app.add_option("--set", overrides, "override a scene parameter, key=value (repeatable)")
        ->allow_extra_args(false);
    app.add_flag("--resume", resume, "skip frames whose mesh file is complete and was made with these settings");
    app.add_option("--threads", threads, "worker threads; 0: every core")->check(CLI::NonNegativeNumber);
    const auto validate = [&] {
        if (!(adaptivity >= 0 && adaptivity <= 1))
            throw CLI::ValidationError("--adaptivity", "expected a value in [0, 1], got " + formatNumber(adaptivity));
        if (!(scale > 0 && std::isfinite(scale)))
            throw CLI::ValidationError("--scale", "expected a finite value > 0, got " + formatNumber(scale));
        if (app.count("--size-mm") && !(sizeMm > 0 && std::isfinite(sizeMm)))
            throw CLI::ValidationError("--size-mm", "expected a finite value > 0, got " + formatNumber(sizeMm));
    };
    if (auto code = parseArguments(app, argc, argv, "mesh", 2, validate)) return *code;

    const Scene scene = loadScene(scenePath, overrides);
    const std::vector<int> frames = frameList.empty() ? std::vector<int>{frame} : parseFrameList(frameList);
    if (!hasFramePattern(output) && frames.size() > 1)
        throw ValueError("'" + output + "' has no frame placeholder (# or %04d) but " + std::to_string(frames.size()) +
                         " frames are meshed");
    const mesh::MeshFormat format = mesh::meshFormatFor(output);

    mesh::MeshOptions options;
    options.adaptivity = adaptivity;
    options.normals = normals;
    options.iterations = format == mesh::MeshFormat::Ply; // only PLY carries them
    options.scale = scale;
    options.fitSize = sizeMm;
    // The tag names the scene (file + --set) and everything that changes the mesh, so
    // --resume never keeps a mesh made with other settings.
    const std::string id = hex16(fnv1a(sceneHash(scene) + " adaptivity=" + formatNumber(adaptivity) +
                                 " scale=" + formatNumber(scale) + " size_mm=" + formatNumber(sizeMm) +
                                 " normals=" + std::to_string(int(normals))));
    const std::string units = sizeMm > 0 ? " mm" : "";

    // Refused before any work: frames the loader could not check, outputs that cannot be files.
    for (int f : frames) {
        validateFrame(scene, evaluateFrame(scene, f));
        checkOutputPath(expandFramePattern(output, f));
    }

    const ThreadLimit limit(threads);
    const StopSignals signals;
    std::optional<fractal::Volume> volume;
    std::optional<FrameParams> volumeParams;
    int meshed = 0, skipped = 0;
    double buildSeconds = 0, meshSeconds = 0, writeSeconds = 0;
    const Clock::time_point start = Clock::now();
    bool interrupted = false;
    for (int f : frames) {
        if (interruptSignal()) {
            interrupted = true;
            break;
        }
        const std::string path = std::filesystem::path(expandFramePattern(output, f)).lexically_normal().string();
        const std::string tag = "hamilton " + std::string(kVersion) + " mesh " + id + " frame " + std::to_string(f) + units;
        if (resume && mesh::isMeshFileComplete(path, tag)) {
            ++skipped;
            std::cerr << "hamilton: mesh: frame " << f << ": complete on disk, skipped\n";
            continue;
        }
        const FrameParams params = evaluateFrame(scene, f);
        try {
            Clock::time_point t = Clock::now();
            double buildTime = 0;
            if (!(volume && volumeParams && isSameVolume(*volumeParams, params))) {
                volume.reset();
                fractal::BuildOptions build;
                build.buildDensity = false;
                build.buildIterations = options.iterations;
                volume = fractal::buildVolume(params.fractal, params.volume, build);
                volumeParams = params;
                buildTime = secondsSince(t);
            }
            checkInterrupt();
            t = Clock::now();
            mesh::MeshTimes times;
            const mesh::Mesh m = mesh::meshVolume(*volume, options, &times);
            const double meshTime = secondsSince(t);
            checkInterrupt();
            t = Clock::now();
            mesh::writeMesh(path, m, tag);
            const double writeTime = secondsSince(t);
            buildSeconds += buildTime, meshSeconds += meshTime, writeSeconds += writeTime;
            ++meshed;

            std::error_code ec;
            const double mib = double(std::filesystem::file_size(path, ec)) / double(1 << 20);
            char line[512];
            std::snprintf(line, sizeof line,
                          "hamilton: mesh: frame %d: %zu points, %zu triangles, %zu quads%s; build %.2f s, "
                          "mesh %.2f s, write %.2f s, %.1f MiB -> %s\n",
                          f, m.points.size(), m.triangles.size(), m.quads.size(),
                          sizeMm > 0 ? (", " + formatNumber(m.scale, 6) + " mm per world unit").c_str() : "",
                          buildTime, meshTime, writeTime, mib, path.c_str());
            std::cerr << line;
            if (check) {
                const mesh::MeshStats s = mesh::meshStats(m);
                std::cerr << "hamilton: mesh: frame " << f << ": " << (s.isWatertight() ? "watertight" : "NOT watertight")
                          << ": " << s << "\n";
            }
        } catch (const Interrupted&) {
            interrupted = true;
            break;
        }
    }
    if (interruptSignal()) removeAllTemporaries();
    char summary[256];
    std::snprintf(summary, sizeof summary,
                  "hamilton: mesh: %zu frames (%d meshed, %d skipped) in %.2f s: build %.2f s, mesh %.2f s, "
                  "write %.2f s\n",
                  frames.size(), meshed, skipped, secondsSince(start), buildSeconds, meshSeconds, writeSeconds);
    std::cerr << summary;
    if (interrupted) {
        std::cerr << "hamilton: interrupted after " << meshed + skipped << " of " << frames.size()
                  << " frames; temporary files removed. Resume with:\n  " << resumeCommand(argc, argv) << "\n";
        return 130;
    }
    return 0;
}

} // namespace hamilton::cli
