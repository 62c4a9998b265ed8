// hamilton mesh SCENE --output PATTERN.{ply,obj,stl} [--frame N | --frames LIST] [--adaptivity A]
//                     [--scale S | --size-mm L] [--normals] [--check] [--set key=value]... [--resume]
//                     [--threads N]
// Meshes the `surface` level set of each frame: parses, then batch::meshBatch
// (batch/batch.h) builds, meshes and writes each frame.

#include "commands.h"

#include "batch/batch.h"
#include "core/scene.h"
#include "util/format.h"
#include "util/frames.h"
#include "util/parallel.h"
#include "util/printable.h"
#include "util/progress.h"

#include "arguments.h"

#include <cmath>
#include <iostream>

namespace hamilton::cli {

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
        "count as the float property 'iterations', the render's colors as uchar red, green, blue), OBJ (text; "
        "quads and triangles; colors as 'v x y z r g b') or STL (binary; "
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
    batch::BatchOptions options;
    options.frames = frameList.empty() ? std::vector<int>{frame} : parseFrameList(frameList);
    if (!hasFramePattern(output) && options.frames.size() > 1)
        throw ValueError(quotedName(output) + " has no frame placeholder (# or %04d) but " +
                         std::to_string(options.frames.size()) + " frames are meshed");
    options.resume = resume;
    options.interactive = Progress::isStderrTerminal();
    options.processEndsAfter = true; // the last volume goes with the exit
    batch::MeshBatchSettings settings;
    settings.output = output;
    settings.mesh.adaptivity = adaptivity;
    settings.mesh.normals = normals;
    settings.mesh.scale = scale;
    settings.mesh.fitSize = sizeMm;
    settings.check = check;

    const ThreadLimit limit(threads);
    const batch::BatchSummary summary = batch::meshBatch(scene, settings, options);
    if (summary.interrupted) {
        std::cerr << "hamilton: interrupted after " << summary.rendered + summary.skipped << " of " << summary.frames
                  << " frames; temporary files removed. Resume with:\n  " << resumeCommand(argc, argv) << "\n";
        return 130;
    }
    return 0;
}

} // namespace hamilton::cli
