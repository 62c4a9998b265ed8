#pragma once
/// \file submit.h
/// `hamilton farm slurm` as steps: plan (check the request against the cluster
/// with sinfo, find the chunks with missing or incomplete frames, leave out those
/// still queued or running by squeue), write the two scripts, and submit them with
/// sbatch, or print how to. Slurm's programs are run through a ProgramRunner, so
/// tests can answer for them.

#include "farm/sequence.h"
#include "farm/slurm.h"
#include "util/process.h"

#include <functional>
#include <string>
#include <vector>

namespace hamilton::farm {

/// Runs a program and returns what it printed (util/process.h's runProgram, or a
/// stand-in in tests).
using ProgramRunner = std::function<ProgramResult(const std::vector<std::string>&)>;

/// Runs a Slurm command that must succeed and returns its stdout. Throws IoError
/// "cannot run PROGRAM: REASON (is Slurm's client, ... installed?)" when it cannot
/// start, Error "PROGRAM failed (exit N): STDERR" when it fails.
std::string runSlurm(const std::vector<std::string>& args, const ProgramRunner& run = runProgram);

/// The options of `hamilton farm slurm` beyond the sequence.
struct SlurmOptions {
    int chunk = 10;          ///< frames per array task
    std::string partition;   ///< "" for the cluster's default
    int cpusPerTask = 1;     ///< CPUs and render threads per array task
    int maxRunning = 0;      ///< at most this many tasks at once, 0 for no limit
    std::string script;      ///< the array script; "" for OUTDIR/farm/JOBNAME.sh
    std::string summary;     ///< the summary file; "" for OUTDIR/logs/JOBNAME.summary.txt
    bool submit = false;     ///< submit with sbatch (else only write the scripts)
};

/// What one run of `hamilton farm slurm` will do.
struct SubmissionPlan {
    SlurmRequest request;                  ///< every path absolute; submit: the chunks to render
    std::string scriptPath;                ///< the array script
    std::string summaryScriptPath;         ///< the summary job's script (SCRIPT less .sh, + .summary.sh)
    bool clusterChecked = false;           ///< false when no cluster answered sinfo (only without submit)
    SequenceStatus status;                 ///< the frames on disk now
    std::size_t inFlight = 0;              ///< chunks with missing frames left out as queued or running
    std::vector<std::string> earlierJobs;  ///< array jobs of this request still queued or running, ascending

    bool isEmpty() const { return request.submit.empty(); }
};

/// Loads the sequence, checks the request (checkCounts, then checkRequest against
/// `sinfo`), and finds what is left to render. Without options.submit a missing or
/// failing sinfo leaves the request unchecked (clusterChecked false) and squeue
/// unasked; with it, that is an error. Throws ValueError for a request the cluster
/// cannot run, IoError or Error when a Slurm command cannot run or fails.
SubmissionPlan planSubmission(const SequenceRequest& sequence, const SlurmOptions& options,
                              const ProgramRunner& run = runProgram);

/// Creates the log directory (sbatch does not) and writes both scripts (mode 0755).
/// Throws IoError.
void writeScripts(const SubmissionPlan& plan);

/// The shell command that submits the written scripts by hand:
/// `jobid=$(sbatch --parsable SCRIPT) && sbatch --parsable --dependency=... SUMMARY`.
std::string manualSubmitCommand(const SubmissionPlan& plan);

/// The job ids that submitJobs got back.
struct SubmittedJobs {
    std::string arrayJob;
    std::string summaryJob;
};

/// Submits the array script, then the summary script depending on it (and on the
/// earlier arrays still running). Throws as runSlurm, ValueError when sbatch's answer
/// holds no job id.
SubmittedJobs submitJobs(const SubmissionPlan& plan, const ProgramRunner& run = runProgram);

} // namespace hamilton::farm
