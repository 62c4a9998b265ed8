#pragma once
/// \file summary.h
/// The summary that `hamilton farm status --summary` writes (the summary job of
/// `hamilton farm slurm` runs it): the scene, the frames by state, the failed
/// frames, and the time per frame.

#include "farm/sequence.h"
#include "farm/slurm.h"

#include <set>
#include <string>
#include <vector>

namespace hamilton::farm {

/// Seconds per frame from file mtimes: within a chunk one task renders the frames
/// one after another, so the interval between the files of consecutive frames of a
/// chunk is one frame's time (volume build, render, write). Only pairs of
/// consecutive frames that are both `done` count; the first frame of a chunk,
/// which also loads the scene, is left out.
std::vector<double> mtimeIntervals(const std::string& pattern, const std::vector<std::vector<int>>& chunks,
                                   const std::set<int>& done);

/// The summary text: "scene:", "scene_hash:", "output:", the status counts,
/// "failed:" (missing and incomplete frames, or "none"), "complete: yes|no", then
/// time_per_frame from mtimes over chunks of `chunk` frames and, when the EXR
/// headers record it, render_time_per_frame (timingLine, slurm.h).
std::string statusSummary(const Sequence& sequence, const SequenceStatus& status, int chunk);

} // namespace hamilton::farm
