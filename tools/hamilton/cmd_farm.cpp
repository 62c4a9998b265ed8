// hamilton farm slurm|status: render a frame list on a Slurm cluster by job arrays,
// and report which frames of a sequence are on disk. Argument parsing and printing
// only: the scripts, chunking and checks live in farm/slurm.h, the planning and
// submission in farm/submit.h, the EXR completeness test in farm/status.h, the
// summary in farm/summary.h.

#include "commands.h"

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/printable.h"
#include "farm/sequence.h"
#include "farm/slurm.h"
#include "farm/status.h"
#include "farm/submit.h"
#include "farm/summary.h"

#include "arguments.h"

#include <iostream>
#include <string>
#include <vector>

namespace hamilton::cli {

namespace {

const char* const kDescription =
    "Render frame ranges on a Slurm cluster by job arrays.\n\n"
    "  hamilton farm slurm SCENE --frames 1-1000 --chunk 10 --output PATTERN [--submit]\n"
    "      writes a job-array script (one chunk of frames per array task, rendered with\n"
    "      --resume) and a summary job that runs after it; --submit submits both. Run the\n"
    "      same command again to submit only the chunks with missing or incomplete frames.\n"
    "  hamilton farm status SCENE --frames LIST --output PATTERN [--summary FILE]\n"
    "      counts the frames done, missing and incomplete; exit 0 only when complete.";

std::string joined(const std::vector<std::string>& words)
{
    std::string text;
    for (const std::string& w : words) text += (text.empty() ? "" : ", ") + w;
    return text;
}

void addSequenceOptions(CLI::App* app, farm::SequenceRequest& o)
{
    app->add_option("SCENE", o.scene, "the scene file (TOML)")->required();
    app->add_option("--frames", o.frames, "frame list, e.g. 1-1000 or 1-120x2 (default: the scene's animation)");
    app->add_option("--output", o.output, "EXR frame pattern, e.g. out/julia.####.exr")->required();
    app->add_option("--vdb", o.vdb, "VDB frame pattern, as for hamilton render (default: the scene's output.vdb)");
    app->add_option("--set", o.overrides, "override a scene parameter, key=value (repeatable)");
}

int runStatus(const farm::SequenceRequest& o, const std::string& summaryPath, int chunk)
{
    const farm::Sequence seq = farm::loadSequence(o);
    const farm::SequenceStatus status = farm::exrSequenceStatus(seq.output, seq.frames, seq.hash, seq.vdb, &seq.scene);
    std::cout << status;
    if (!summaryPath.empty()) {
        writeTextFile(farm::absolutePath(summaryPath), farm::statusSummary(seq, status, chunk), OutputKind::Summary);
        std::cerr << "hamilton: farm: wrote " << printable(summaryPath) << "\n";
    }
    return status.isComplete() ? 0 : 1;
}

int runSlurmCommand(const farm::SequenceRequest& o, const farm::SlurmOptions& so)
{
    const farm::SubmissionPlan plan = farm::planSubmission(o, so);
    const farm::SlurmRequest& r = plan.request;
    if (!plan.clusterChecked)
        std::cerr << "hamilton: farm: no Slurm cluster answers here; the request is not checked against one\n";
    if (plan.inFlight > 0) {
        std::cerr << "hamilton: farm: " << plan.inFlight
                  << " chunk(s) with missing frames are still queued or running (job " << joined(plan.earlierJobs)
                  << "); not submitted again\n";
    }
    std::cerr << "hamilton: farm: " << plan.status.done.size() << " of " << plan.status.total() << " frames done; "
              << r.submit.size() << " of " << r.chunks.size() << " chunks to render\n";
    if (plan.isEmpty()) {
        std::cerr << "hamilton: farm: nothing to submit\n";
        return 0;
    }
    farm::writeScripts(plan);
    if (!so.submit) {
        std::cout << plan.scriptPath << "\n"
                  << plan.summaryScriptPath << "\n"
                  << farm::manualSubmitCommand(plan) << "\n";
        return 0;
    }
    const farm::SubmittedJobs jobs = farm::submitJobs(plan);
    std::cerr << "hamilton: farm: submitted array job " << jobs.arrayJob << " (tasks "
              << farm::arraySpec(r.submit, r.maxRunning) << ", logs in " << r.logDir << ") and summary job "
              << jobs.summaryJob << " (writes " << r.summary << ")\n";
    std::cout << "array_job: " << jobs.arrayJob << "\n"
              << "array_tasks: " << farm::arraySpec(r.submit) << "\n"
              << "summary_job: " << jobs.summaryJob << "\n"
              << "script: " << plan.scriptPath << "\n";
    return 0;
}

} // namespace

int runFarm(int argc, char** argv)
{
    CLI::App app(kDescription, "hamilton farm");
    app.require_subcommand(1);
    farm::SequenceRequest slurmSeq, statusSeq;
    farm::SlurmOptions so;
    CLI::App* slurm = app.add_subcommand("slurm", "write (and --submit) a Slurm job array for a frame list");
    addSequenceOptions(slurm, slurmSeq);
    slurm->add_option("--chunk", so.chunk, "frames per array task")->capture_default_str();
    slurm->add_option("--partition", so.partition, "Slurm partition (default: the cluster's default)");
    slurm->add_option("--cpus-per-task", so.cpusPerTask, "CPUs and render threads per array task")
        ->capture_default_str();
    slurm->add_option("--max-running", so.maxRunning, "at most this many array tasks at once (0: no limit)")
        ->capture_default_str();
    slurm->add_option("--script", so.script, "the job-array script to write (default: OUTDIR/farm/JOBNAME.sh)");
    slurm->add_option("--summary", so.summary,
                      "the summary file the final job writes (default: OUTDIR/logs/JOBNAME.summary.txt)");
    slurm->add_flag("--submit", so.submit, "submit the array and the summary job with sbatch");

    std::string summary;
    int statusChunk = 0;
    CLI::App* status = app.add_subcommand("status", "count the frames of a sequence done, missing, incomplete");
    addSequenceOptions(status, statusSeq);
    status->add_option("--summary", summary, "also write a summary (frames, failures, time per frame) to FILE");
    status->add_option("--chunk", statusChunk,
                       "frames per task, to time frames from file mtimes when the EXRs hold no render time");
    if (auto code = parseArguments(app, argc, argv, "farm")) return *code;
    if (slurm->parsed()) return runSlurmCommand(slurmSeq, so);
    return runStatus(statusSeq, summary, statusChunk);
}

} // namespace hamilton::cli
