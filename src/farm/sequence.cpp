#include "farm/sequence.h"

#include "farm/slurm.h"
#include "util/frames.h"

#include <filesystem>

namespace hamilton::farm {

std::string absolutePath(const std::string& path)
{
    return std::filesystem::absolute(std::filesystem::path(path)).lexically_normal().string();
}

Sequence loadSequence(const SequenceRequest& o)
{
    Sequence s;
    s.scene = loadScene(o.scene, o.overrides);
    s.sceneFile = absolutePath(o.scene);
    s.hash = sceneHash(s.scene);
    s.frames = o.frames.empty() ? defaultFrames(s.scene) : parseFrameList(o.frames);
    s.frameText = o.frames.empty() ? formatFrameList(s.frames) : o.frames;
    s.output = absolutePath(o.output);
    // A VDB pattern in the scene file is written (and required by --resume) too.
    const std::string sceneVdb = evaluateFrame(s.scene, s.frames.front()).output.vdb;
    s.vdb = !o.vdb.empty() ? absolutePath(o.vdb) : sceneVdb.empty() ? "" : absolutePath(sceneVdb);
    return s;
}

} // namespace hamilton::farm
