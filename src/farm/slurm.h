#pragma once
/// \file farm.h
/// Rendering a frame sequence on a Slurm cluster with job arrays: chunking, the
/// job-array and summary scripts, checks against the cluster, and the reading of
/// Slurm's answers. Standard library only; running sbatch/sinfo/squeue and reading
/// the EXR files happen beside it (farm/submit.h, farm/status.h).
///
/// Array task i renders chunks[i], a run of consecutive frames of the requested
/// list; the mapping is written into the script as a bash array, so a task's log
/// and its index name the same frames on every re-run. A re-run submits only the
/// indices whose chunk has a missing or incomplete frame (decided from the output
/// files: Slurm keeps no record of a cancelled pending array task) and is not
/// still queued or running under the same job name.

#include <map>
#include <ostream>
#include <string>
#include <vector>

namespace hamilton::farm {

/// A frame list that parseFrameList reads back as the same frames in the same
/// order: ascending runs of 3 or more with a constant step become `A-B` (step 1)
/// or `A-BxS`, the rest single frames, comma-separated ("1-3,7", "1-9x2,20").
std::string formatFrameList(const std::vector<int>& frames);

/// Splits `frames`, in order, into chunks of `chunkSize` frames (the last may be
/// shorter). Throws ValueError when chunkSize < 1 or frames is empty.
std::vector<std::vector<int>> chunkFrames(const std::vector<int>& frames, int chunkSize);

/// Slurm's --array value for ascending, distinct `indices`: runs as `A-B`, the
/// rest single, comma-separated, then `%maxRunning` when maxRunning > 0 ("0-3%2",
/// "1,4-6"). Throws ValueError when indices is empty.
std::string arraySpec(const std::vector<int>& indices, int maxRunning = 0);

/// `word` quoted for a POSIX shell (single quotes; bare when it only holds
/// characters that need none).
std::string shellQuote(const std::string& word);

/// `value` as one argument of an `#SBATCH` line: as it is when it holds only
/// shellQuote's plain characters, else in double quotes with `"` and `\` escaped by
/// a backslash (sbatch's directive parser: a space or `#` outside quotes ends the
/// value). Control characters never get here: the scripts refuse them.
std::string directiveQuote(const std::string& value);

/// One `hamilton farm slurm` request, every path absolute.
struct SlurmRequest {
    std::string hamilton;                    ///< the hamilton binary
    std::string scene;                       ///< the scene file
    std::string output;                      ///< EXR frame pattern
    std::string vdb;                         ///< VDB frame pattern, "" for none
    std::vector<std::string> overrides;      ///< `--set` values, "key=value"
    std::string frames;                      ///< the whole frame list (for the summary job)
    std::vector<std::vector<int>> chunks;    ///< every chunk; array index i renders chunks[i]
    std::vector<int> submit;                 ///< the array indices to submit, ascending
    std::string jobName;                     ///< the array's job name; the summary's adds "-summary"
    std::string partition;                   ///< "" for the cluster's default partition
    int cpusPerTask = 1;                     ///< CPUs (and render threads) per array task
    int maxRunning = 0;                      ///< the array's `%N` throttle, 0 for none
    std::string logDir;                      ///< task logs: LOGDIR/%A_%a.log
    std::string summary;                     ///< the summary file the final job writes
};

/// A stable job name for a request: `hamilton-STEM-HASH`, STEM the scene file's
/// name without extension, HASH 8 hex digits of FNV-1a over the scene path, the
/// frame list, the chunk size, the output patterns and the overrides.
std::string jobNameFor(const SlurmRequest& request, int chunkSize);

/// Throws ValueError "WHAT 'TEXT' holds the control character 0xNN at byte I; ..."
/// (TEXT with control characters as \xNN) when a path, option or name of `request`
/// that reaches a script holds one. arrayScript and summaryScript check it too.
void checkScriptTexts(const SlurmRequest& request);

/// The job-array script: #SBATCH lines (job name, array, cpus-per-task, output,
/// partition), the chunk table, and `hamilton render SCENE --frames CHUNK --output
/// PATTERN [--vdb PATTERN] [--set k=v]... --resume --threads ${SLURM_CPUS_PER_TASK:-1}`.
std::string arrayScript(const SlurmRequest& request);

/// The summary job's script: `hamilton farm status SCENE --frames LIST --output
/// PATTERN [--vdb PATTERN] [--set k=v]... --chunk N --summary FILE`
/// over the whole frame list (N, the chunk size, lets it time frames from file
/// mtimes); it fails (and Slurm records the failure) when frames are missing.
std::string summaryScript(const SlurmRequest& request);

/// The summary job's --dependency value: `afterok:ARRAY` for the array just
/// submitted, plus `afterany:JOB` for each earlier array of the same request that
/// still has tasks queued or running (those tasks may hold frames the summary checks).
std::string summaryDependency(const std::string& arrayJobId,
                              const std::vector<std::string>& earlierArrayJobIds);

/// sbatch's arguments for the summary job (without the `sbatch` itself).
std::vector<std::string> summarySbatchArguments(const std::string& dependency,
                                                const std::string& summaryScriptPath);

/// What a cluster offers, from `sinfo -h -N -o "%P %c"` (one line per node and
/// partition, the default partition marked with '*').
struct ClusterInfo {
    std::map<std::string, int> maxCpusPerNode;  ///< partition → CPUs of its largest node
    std::string defaultPartition;               ///< "" when none is marked
};

/// Parses the output of `sinfo -h -N -o "%P %c"`. Throws ValueError on a malformed line.
ClusterInfo parseSinfo(const std::string& text);

/// Refuses a chunk size or CPU count below 1, naming the option. Throws ValueError.
void checkCounts(int chunkSize, int cpusPerTask);

/// Refuses what cannot run, with a message naming the option: chunk < 1,
/// cpus-per-task < 1, an unknown partition (or none given and no default), more
/// CPUs per task than any node of the partition has (Slurm would accept the job
/// and leave it pending forever). Throws ValueError.
void checkRequest(int chunkSize, int cpusPerTask, const std::string& partition,
                  const ClusterInfo& cluster);

/// The job id in sbatch's answer: "Submitted batch job 42", or "42" / "42;cluster"
/// (--parsable). Throws ValueError when there is none.
std::string parseSbatchJobId(const std::string& text);

/// Array tasks still queued or running, from `squeue -h -r -o "%F %K"`
/// (array job id, task index; "N/A" for jobs that are not arrays, skipped).
struct QueuedTask {
    std::string arrayJobId;
    int index = 0;
};
std::vector<QueuedTask> parseSqueueTasks(const std::string& text);

/// The state of one output frame.
enum class FrameState {
    Done,        ///< complete as `hamilton render --resume` decides (farm/status.h)
    Missing,     ///< no EXR
    Incomplete,  ///< an EXR that does not read back, names another scene, frame or render
                 ///< mode, or lacks its requested VDB
};
const char* frameStateName(FrameState state);

/// The frames of a sequence by state, each in the order requested.
struct SequenceStatus {
    std::vector<int> done, missing, incomplete;
    bool isComplete() const { return missing.empty() && incomplete.empty(); }
    std::size_t total() const { return done.size() + missing.size() + incomplete.size(); }
};

/// Sorts `frames` by `state(frame)`.
template <typename StateOf>
SequenceStatus sequenceStatus(const std::vector<int>& frames, StateOf&& state)
{
    SequenceStatus s;
    for (int f : frames) {
        switch (state(f)) {
        case FrameState::Done: s.done.push_back(f); break;
        case FrameState::Missing: s.missing.push_back(f); break;
        case FrameState::Incomplete: s.incomplete.push_back(f); break;
        }
    }
    return s;
}

/// "frames: 12 (1-12)\ndone: 9 (1-3,7-12)\nmissing: 3 (4-6)\nincomplete: 0\n"
/// (an empty list prints no parentheses).
std::ostream& operator<<(std::ostream& os, const SequenceStatus& s);

/// One line of the summary: "KEY: median M s, mean A s, min L s, max H s over N
/// frames (SOURCE)\n" (3 decimals), or "KEY: unknown (SOURCE: no samples)\n". The
/// median of an even count is the mean of the two middle values.
std::string timingLine(const std::string& key, const std::vector<double>& seconds, const std::string& source);

/// The indices of the chunks holding a frame that is not done.
std::vector<int> chunksToRender(const std::vector<std::vector<int>>& chunks,
                                const SequenceStatus& status);

} // namespace hamilton::farm
