// hamilton render SCENE [--frames 1-120x2] [--output PATTERN] [--set key=value]...
//                       [--resume] [--threads N] [--vdb PATTERN] [--direct]
// Renders frames of a scene to multi-layer EXR, or to PNG, JPEG, ... (the beauty),
// with an optional preview picture per frame (batch/batch.h does the work).

#include "commands.h"

#include "batch/batch.h"
#include "core/scene.h"
#include "farm/slurm.h"
#include "util/frames.h"
#include "util/parallel.h"
#include "util/printable.h"
#include "util/progress.h"

#include "arguments.h"

#include <filesystem>
#include <iostream>

namespace hamilton::cli {

namespace {

std::string absolute(const std::string& path) { return std::filesystem::absolute(path).lexically_normal().string(); }

/// The files a batch wrote, on one line: each path for a single frame
/// ("hamilton: wrote /w/out/frame.0001.exr, /w/out/preview.0001.png"), else the
/// patterns with the frames ("hamilton: wrote 120 frames (1-120): /w/out/frame.####.exr,
/// previews /w/out/preview.####.png"), so a 120-frame batch stays one line.
std::string writtenLine(const Scene& scene, const batch::BatchSummary& summary)
{
    if (summary.frameSeconds.empty()) return "";
    std::vector<int> frames;
    for (const auto& entry : summary.frameSeconds) frames.push_back(entry.first);
    const OutputSettings o = evaluateFrame(scene, frames.front()).output;
    const std::vector<std::pair<const char*, std::string>> outputs = {
        {"", o.image}, {"previews ", o.preview}, {"volumes ", o.vdb}};
    std::string line = "hamilton: wrote ";
    if (frames.size() > 1) line += std::to_string(frames.size()) + " frames (" + farm::formatFrameList(frames) + "): ";
    bool first = true;
    for (const auto& [what, pattern] : outputs) {
        if (pattern.empty()) continue;
        line += (first ? "" : ", ") + std::string(frames.size() > 1 ? what : "") +
                printable(absolute(frames.size() > 1 ? pattern : expandFramePattern(pattern, frames.front())));
        first = false;
    }
    return line;
}

} // namespace

int runRender(int argc, char** argv)
{
    std::string scenePath, frameList, output, vdb;
    std::vector<std::string> overrides;
    bool resume = false, direct = false;
    int threads = 0;
    CLI::App app("Render frames of a scene to multi-layer EXR. Without --frames: the scene's animation range, "
                 "or frame 1 for a still.",
                 "hamilton render");
    app.add_option("SCENE", scenePath, "the scene file (TOML)")->required();
    app.add_option("--frames", frameList, "frame list: 5, 1-120x2, 1-10,20-30");
    app.add_option("--output", output,
                   "frame pattern (# per digit or %04d): .exr holds every layer; .png, .jpg, .tif, .hdr, ... the "
                   "beauty; default: the scene's output.image. It replaces the scene file's outputs: its preview "
                   "and VDB are not written (unless --vdb or --set names them)");
    app.add_option("--set", overrides, "override a scene parameter, key=value (repeatable)")
        ->allow_extra_args(false);
    app.add_flag("--resume", resume, "skip frames whose EXR is complete and names this scene and frame");
    app.add_option("--threads", threads, "worker threads; 0: every core")->check(CLI::NonNegativeNumber);
    app.add_option("--vdb", vdb, "also write each frame's volume to this frame pattern (julia_####.vdb)");
    app.add_flag("--direct", direct, "render the analytic distance estimate (no volume)");
    if (auto code = parseArguments(app, argc, argv, "render")) return *code;

    Scene scene = loadScene(scenePath, overrides);
    // The hash names the scene and its --set overrides, not where the frames go
    // (`hamilton farm status` computes it the same way).
    const std::string hash = sceneHash(scene);
    // --output and --vdb are relative to the working directory, not the scene. A
    // render redirected by --output writes nothing else the scene file names: not its
    // preview, not its VDB (what this command line asks, by --vdb or --set, it
    // writes), so a test render never overwrites a sequence's files (which --resume
    // would then call complete).
    if (!output.empty()) {
        scene.base.output.image = absolute(output);
        if (!isSetByOverride(scene, "output.preview")) scene.base.output.preview.clear();
        if (!isSetByOverride(scene, "output.vdb")) scene.base.output.vdb.clear();
    }
    if (!vdb.empty()) scene.base.output.vdb = absolute(vdb);
    batch::BatchOptions options;
    options.frames = framesToRender(scene, frameList);  // warns outside the animation range
    for (const std::string* pattern : {&scene.base.output.image, &scene.base.output.vdb, &scene.base.output.preview}) {
        if (!pattern->empty() && !hasFramePattern(*pattern) && options.frames.size() > 1)
            throw ValueError(quotedName(*pattern) + " has no frame placeholder (# or %04d) but " +
                             std::to_string(options.frames.size()) + " frames are rendered");
    }
    options.sceneHash = hash;
    options.resume = resume;
    options.direct = direct;
    options.interactive = Progress::isStderrTerminal();
    options.processEndsAfter = true; // the last volume goes with the exit
    const ThreadLimit limit(threads);
    const batch::BatchSummary summary = batch::renderBatch(scene, options);
    const std::string written = writtenLine(scene, summary);
    if (!written.empty()) std::cerr << written << "\n";
    if (summary.interrupted) {
        std::cerr << "hamilton: interrupted after " << summary.rendered + summary.skipped << " of " << summary.frames
                  << " frames; temporary files removed. Resume with:\n  " << resumeCommand(argc, argv) << "\n";
        return 130;
    }
    return 0;
}

} // namespace hamilton::cli
