#include "farm/status.h"

#include "util/frames.h"
#include "batch/batch.h"

#include <OpenImageIO/imageio.h>

#include <cstdlib>
#include <filesystem>
#include <memory>

namespace hamilton::farm {

namespace {

std::unique_ptr<OIIO::ImageInput> openHeader(const std::string& path)
{
    auto in = OIIO::ImageInput::open(path);
    if (!in) (void)OIIO::geterror();  // clear the thread's pending error message
    return in;
}

} // namespace

farm::FrameState exrFrameState(const std::string& path, const std::string& sceneHash, int frame,
                               const std::string& vdbPath)
{
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return farm::FrameState::Missing;
    const bool complete = batch::isFrameComplete(path, sceneHash, frame, "volume") &&
                          (vdbPath.empty() || batch::isVolumeFileComplete(vdbPath));
    return complete ? farm::FrameState::Done : farm::FrameState::Incomplete;
}

farm::SequenceStatus exrSequenceStatus(const std::string& pattern, const std::vector<int>& frames,
                                       const std::string& sceneHash, const std::string& vdbPattern)
{
    return farm::sequenceStatus(frames, [&](int f) {
        return exrFrameState(expandFramePattern(pattern, f), sceneHash, f,
                             vdbPattern.empty() ? "" : expandFramePattern(vdbPattern, f));
    });
}

std::optional<double> exrRenderSeconds(const std::string& path)
{
    const auto in = openHeader(path);
    if (!in) return std::nullopt;
    const OIIO::ParamValue* p = in->spec().find_attribute("hamilton:render_seconds");
    std::optional<double> seconds;
    if (p && p->type() == OIIO::TypeDesc::FLOAT) seconds = p->get_float();
    else if (p && p->type() == OIIO::TypeDesc::STRING) {
        const std::string text = p->get_string();
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (end && *end == '\0' && !text.empty()) seconds = v;
    }
    in->close();
    return seconds;
}

} // namespace hamilton::farm
