#pragma once
/// \file farm_status.h
/// Which frames of a sequence are on disk, decided from the EXR headers in the
/// same way as `hamilton render --resume`: a frame is done when its file opens as
/// an image whose header names this scene (string attribute "hamilton:scene_hash")
/// and this frame (int attribute "hamilton:frame"). Frames are written to a
/// temporary and renamed (core/atomic_file.h), so a file that exists is whole; only
/// the header is read.

#include "core/farm.h"

#include <optional>
#include <string>
#include <vector>

namespace hamilton::render {

/// The state of the EXR at `path` for `frame` of the scene with hash `sceneHash`.
farm::FrameState exrFrameState(const std::string& path, const std::string& sceneHash, int frame);

/// The states of every frame of `pattern` (expandFramePattern) for `frames`.
farm::SequenceStatus exrSequenceStatus(const std::string& pattern, const std::vector<int>& frames,
                                       const std::string& sceneHash);

/// The render time of one frame as its EXR header records it (float or string
/// attribute "hamilton:render_seconds", wall-clock seconds), or nothing.
std::optional<double> exrRenderSeconds(const std::string& path);

} // namespace hamilton::render
