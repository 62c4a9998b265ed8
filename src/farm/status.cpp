#include "farm/status.h"

#include "util/frames.h"
#include "batch/batch.h"
#include "core/scene.h"
#include "image/frame_file.h"

#include <cstdlib>
#include <filesystem>

namespace hamilton::farm {

farm::FrameState exrFrameState(const std::string& path, const std::string& sceneHash, int frame,
                               const std::string& vdbPath, int width, int height)
{
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return farm::FrameState::Missing;
    // The preview its header names (hamilton:preview) is checked by isFrameComplete.
    const bool complete = batch::isFrameComplete(path, sceneHash, frame, "volume", width, height) &&
                          (vdbPath.empty() || batch::isVolumeFileComplete(vdbPath));
    return complete ? farm::FrameState::Done : farm::FrameState::Incomplete;
}

farm::SequenceStatus exrSequenceStatus(const std::string& pattern, const std::vector<int>& frames,
                                       const std::string& sceneHash, const std::string& vdbPattern,
                                       const Scene* scene)
{
    return farm::sequenceStatus(frames, [&](int f) {
        int width = 0, height = 0;  // any size
        if (scene) {
            const RenderSettings render = evaluateFrame(*scene, f).render;
            width = render.width;
            height = render.height;
        }
        return exrFrameState(expandFramePattern(pattern, f), sceneHash, f,
                             vdbPattern.empty() ? "" : expandFramePattern(vdbPattern, f), width, height);
    });
}

std::optional<double> exrRenderSeconds(const std::string& path)
{
    // A float attribute or a number as text (as render writes it).
    const std::optional<std::string> text = image::readHeaderAttribute(path, "hamilton:render_seconds");
    if (!text || text->empty()) return std::nullopt;
    char* end = nullptr;
    const double v = std::strtod(text->c_str(), &end);
    if (!end || *end != '\0') return std::nullopt;
    return v;
}

} // namespace hamilton::farm
