#include "farm/submit.h"

#include "farm/status.h"
#include "util/atomic_file.h"
#include "util/error.h"

#include <filesystem>
#include <set>

namespace hamilton::farm {

namespace {

namespace fs = std::filesystem;

std::string trimmed(std::string s)
{
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    return s;
}

/// Runs a Slurm program; a program that cannot start gets a hint about installing Slurm.
ProgramResult runSlurmProgram(const std::vector<std::string>& args, const ProgramRunner& run)
{
    try {
        return run(args);
    } catch (const IoError& e) {
        throw IoError(std::string(e.what()) + " (is Slurm's client, Debian package slurm-client, installed?)");
    }
}

/// SCRIPT without a trailing ".sh", plus ".summary.sh".
std::string summaryScriptFor(std::string scriptPath)
{
    if (scriptPath.size() > 3 && scriptPath.compare(scriptPath.size() - 3, 3, ".sh") == 0)
        scriptPath.resize(scriptPath.size() - 3);
    return scriptPath + ".summary.sh";
}

/// The request with every path, the job name and the chunks, but nothing to submit yet.
SlurmRequest slurmRequest(const SequenceRequest& o, const Sequence& seq, const SlurmOptions& so)
{
    SlurmRequest r;
    r.hamilton = commandExecutable();
    r.scene = seq.sceneFile;
    r.output = seq.output;
    r.vdb = o.vdb.empty() ? "" : seq.vdb;  // a scene's own output.vdb needs no option
    r.overrides = o.overrides;
    r.frames = seq.frameText;
    r.chunks = chunkFrames(seq.frames, so.chunk);
    r.partition = so.partition;
    r.cpusPerTask = so.cpusPerTask;
    r.maxRunning = so.maxRunning;
    r.jobName = jobNameFor(r, so.chunk);
    const fs::path outDir = fs::path(r.output).parent_path();
    r.logDir = (outDir / "logs").string();
    r.summary = so.summary.empty() ? (outDir / "logs" / (r.jobName + ".summary.txt")).string()
                                   : absolutePath(so.summary);
    checkScriptTexts(r); // before any folder is made for it
    return r;
}

} // namespace

std::string runSlurm(const std::vector<std::string>& args, const ProgramRunner& run)
{
    const ProgramResult r = runSlurmProgram(args, run);
    if (r.status != 0) {
        throw Error(args[0] + " failed (exit " + std::to_string(r.status) + "): " +
                    trimmed(r.err.empty() ? r.out : r.err));
    }
    return r.out;
}

SubmissionPlan planSubmission(const SequenceRequest& o, const SlurmOptions& so, const ProgramRunner& run)
{
    checkCounts(so.chunk, so.cpusPerTask);
    const Sequence seq = loadSequence(o);
    SubmissionPlan plan;
    SlurmRequest& r = plan.request;
    r = slurmRequest(o, seq, so);
    const fs::path outDir = fs::path(r.output).parent_path();
    plan.scriptPath =
        so.script.empty() ? (outDir / "farm" / (r.jobName + ".sh")).string() : absolutePath(so.script);
    plan.summaryScriptPath = summaryScriptFor(plan.scriptPath);

    // Refuse what the cluster cannot run, before anything is written or submitted.
    const ProgramResult sinfo = [&] {
        try {
            return runSlurmProgram({"sinfo", "-h", "-N", "-o", "%P %c"}, run);
        } catch (const IoError&) {
            if (so.submit) throw;
            return ProgramResult{};
        }
    }();
    plan.clusterChecked = sinfo.status == 0;
    if (plan.clusterChecked) {
        checkRequest(so.chunk, so.cpusPerTask, so.partition, parseSinfo(sinfo.out));
    } else if (so.submit) {
        throw Error("sinfo failed (exit " + std::to_string(sinfo.status) + "): " + trimmed(sinfo.err));
    }

    // What is left to do: chunks with a frame not done, less those still queued or
    // running under this request's job name.
    plan.status = exrSequenceStatus(r.output, seq.frames, seq.hash, seq.vdb, &seq.scene);
    std::vector<int> todo = chunksToRender(r.chunks, plan.status);
    if (plan.clusterChecked) {
        const std::string queued = runSlurm({"squeue", "-h", "-r", "-n", r.jobName, "-t",
                                             "pending,running,suspended,configuring,completing", "-o", "%F %K"},
                                            run);
        std::set<int> inFlight;
        std::set<std::string> earlier;
        for (const QueuedTask& t : parseSqueueTasks(queued)) {
            inFlight.insert(t.index);
            earlier.insert(t.arrayJobId);
        }
        std::vector<int> rest;
        for (int i : todo) {
            if (!inFlight.count(i)) rest.push_back(i);
        }
        plan.inFlight = todo.size() - rest.size();
        plan.earlierJobs.assign(earlier.begin(), earlier.end());
        todo = rest;
    }
    r.submit = todo;
    return plan;
}

void writeScripts(const SubmissionPlan& plan)
{
    createDirectories(plan.request.logDir);  // sbatch does not create --output's directory
    writeTextFile(plan.scriptPath, arrayScript(plan.request), OutputKind::Script, 0755);
    writeTextFile(plan.summaryScriptPath, summaryScript(plan.request), OutputKind::Script, 0755);
}

std::string manualSubmitCommand(const SubmissionPlan& plan)
{
    std::string dependencyArgs;
    for (const std::string& a :
         summarySbatchArguments(summaryDependency("$jobid", plan.earlierJobs), plan.summaryScriptPath)) {
        dependencyArgs += " " + (a.find("$jobid") != std::string::npos ? "\"" + a + "\"" : shellQuote(a));
    }
    return "jobid=$(sbatch --parsable " + shellQuote(plan.scriptPath) + ") && sbatch" + dependencyArgs;
}

SubmittedJobs submitJobs(const SubmissionPlan& plan, const ProgramRunner& run)
{
    SubmittedJobs jobs;
    jobs.arrayJob = parseSbatchJobId(runSlurm({"sbatch", "--parsable", plan.scriptPath}, run));
    std::vector<std::string> args{"sbatch"};
    for (const std::string& a :
         summarySbatchArguments(summaryDependency(jobs.arrayJob, plan.earlierJobs), plan.summaryScriptPath))
        args.push_back(a);
    jobs.summaryJob = parseSbatchJobId(runSlurm(args, run));
    return jobs;
}

} // namespace hamilton::farm
