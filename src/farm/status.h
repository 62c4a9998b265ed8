#pragma once
/// \file status.h
/// Which frames of a sequence are on disk, decided exactly as `hamilton render
/// --resume` decides (batch::isFrameComplete, batch.h): a frame is done when its
/// EXR exists, reads back whole, and its header names this scene hash
/// ("hamilton:scene_hash"), this frame ("hamilton:frame") and the volume render
/// mode, and its VDB exists when one is requested. `hamilton farm status` and the
/// re-run of `hamilton farm slurm` use it.

#include "farm/slurm.h"

#include <optional>
#include <string>
#include <vector>

namespace hamilton {
struct Scene;
}

namespace hamilton::farm {

/// The state of `frame` of the scene with hash `sceneHash`: Missing when there is no
/// EXR at `path`, Done when it is complete at `width` × `height` pixels (0: any
/// size; a header that declares another size is not read further) and the VDB at
/// `vdbPath` exists, unless vdbPath is empty; else Incomplete.
farm::FrameState exrFrameState(const std::string& path, const std::string& sceneHash, int frame,
                               const std::string& vdbPath = "", int width = 0, int height = 0);

/// The states of `frames` of the EXR pattern `pattern` (and VDB pattern `vdbPattern`,
/// "" for none), patterns as expandFramePattern reads them; each frame at the size
/// `scene` gives it (null: any size).
farm::SequenceStatus exrSequenceStatus(const std::string& pattern, const std::vector<int>& frames,
                                       const std::string& sceneHash, const std::string& vdbPattern = "",
                                       const Scene* scene = nullptr);

/// The render time of one frame as its EXR header records it (float or string
/// attribute "hamilton:render_seconds", wall-clock seconds), or nothing.
std::optional<double> exrRenderSeconds(const std::string& path);

} // namespace hamilton::farm
