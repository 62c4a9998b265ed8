#include "farm/summary.h"

#include "farm/status.h"
#include "util/frames.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <sstream>

namespace hamilton::farm {

namespace fs = std::filesystem;

std::vector<double> mtimeIntervals(const std::string& pattern, const std::vector<std::vector<int>>& chunks,
                                   const std::set<int>& done)
{
    std::vector<double> intervals;
    for (const std::vector<int>& chunk : chunks) {
        bool hasPrevious = false;
        fs::file_time_type previous{};
        for (int f : chunk) {
            std::error_code ec;
            fs::file_time_type t{};
            if (done.count(f)) t = fs::last_write_time(expandFramePattern(pattern, f), ec);
            if (!done.count(f) || ec) {
                hasPrevious = false;
                continue;
            }
            if (hasPrevious) intervals.push_back(std::chrono::duration<double>(t - previous).count());
            previous = t;
            hasPrevious = true;
        }
    }
    return intervals;
}

std::string statusSummary(const Sequence& seq, const SequenceStatus& status, int chunk)
{
    // Whole frames (volume build, render, write) from file mtimes; the renderer's
    // own time from the EXR headers when they record it.
    const std::set<int> done(status.done.begin(), status.done.end());
    const auto chunks = chunkFrames(seq.frames, std::max(chunk, 1));
    std::string timing = timingLine("time_per_frame", mtimeIntervals(seq.output, chunks, done),
                                    "build, render and write: file mtimes of consecutive frames within a chunk");
    std::vector<double> seconds;
    for (int f : status.done) {
        if (auto t = exrRenderSeconds(expandFramePattern(seq.output, f))) seconds.push_back(*t);
    }
    if (!seconds.empty()) {
        timing += timingLine("render_time_per_frame", seconds,
                             "ray marching and shading: EXR attribute hamilton:render_seconds");
    }
    std::vector<int> failed = status.missing;
    failed.insert(failed.end(), status.incomplete.begin(), status.incomplete.end());
    std::sort(failed.begin(), failed.end());
    std::ostringstream text;
    text << "scene: " << seq.sceneFile << "\n"
         << "scene_hash: " << seq.hash << "\n"
         << "output: " << seq.output << "\n"
         << status << "failed: " << (failed.empty() ? "none" : formatFrameList(failed)) << "\n"
         << "complete: " << (status.isComplete() ? "yes" : "no") << "\n"
         << timing;
    return text.str();
}

} // namespace hamilton::farm
