// hamilton farm slurm|status: render a frame list on a Slurm cluster by job arrays,
// and report which frames of a sequence are on disk. The scripts, chunking and
// checks live in farm/slurm.h, the EXR completeness test in farm/status.h;
// this file parses the command line, runs sinfo/squeue/sbatch and writes files.

#include "commands.h"

#include "util/atomic_file.h"
#include "util/error.h"
#include "farm/slurm.h"
#include "util/frames.h"
#include "core/scene.h"
#include "farm/status.h"

#include "arguments.h"

#include <algorithm>
#include <chrono>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace hamilton::cli {

namespace {

namespace fs = std::filesystem;

const char* const kDescription =
    "Render frame ranges on a Slurm cluster by job arrays.\n\n"
    "  hamilton farm slurm SCENE --frames 1-1000 --chunk 10 --output PATTERN [--submit]\n"
    "      writes a job-array script (one chunk of frames per array task, rendered with\n"
    "      --resume) and a summary job that runs after it; --submit submits both. Run the\n"
    "      same command again to submit only the chunks with missing or incomplete frames.\n"
    "  hamilton farm status SCENE --frames LIST --output PATTERN [--summary FILE]\n"
    "      counts the frames done, missing and incomplete; exit 0 only when complete.";

struct ProgramResult {
    int status = -1;  ///< exit code; 128 + signal when killed
    std::string out, err;
};

/// Runs `args` (args[0] looked up in PATH) without a shell, capturing its output.
ProgramResult runProgram(const std::vector<std::string>& args)
{
    int outPipe[2], errPipe[2];
    if (pipe(outPipe) != 0 || pipe(errPipe) != 0) throw IoError(std::string("pipe: ") + std::strerror(errno));
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_adddup2(&actions, outPipe[1], 1);
    posix_spawn_file_actions_adddup2(&actions, errPipe[1], 2);
    for (int fd : {outPipe[0], outPipe[1], errPipe[0], errPipe[1]}) posix_spawn_file_actions_addclose(&actions, fd);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    pid_t pid = 0;
    const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(outPipe[1]);
    close(errPipe[1]);
    if (rc != 0) {
        close(outPipe[0]);
        close(errPipe[0]);
        throw IoError("cannot run " + args[0] + ": " + std::strerror(rc) +
                      " (is Slurm's client, Debian package slurm-client, installed?)");
    }
    ProgramResult result;
    pollfd fds[2] = {{outPipe[0], POLLIN, 0}, {errPipe[0], POLLIN, 0}};
    std::string* sinks[2] = {&result.out, &result.err};
    int open = 2;
    while (open > 0) {
        if (poll(fds, 2, -1) < 0) {
            if (errno == EINTR) continue;
            break;
        }
        for (int i = 0; i < 2; ++i) {
            if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
            char buffer[4096];
            const ssize_t n = read(fds[i].fd, buffer, sizeof buffer);
            if (n > 0) {
                sinks[i]->append(buffer, std::size_t(n));
            } else if (n == 0 || errno != EINTR) {
                close(fds[i].fd);
                fds[i].fd = -1;
                --open;
            }
        }
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    result.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return result;
}

std::string trimmed(std::string s)
{
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    return s;
}

/// Runs a Slurm command that must succeed; throws Error with its own message otherwise.
std::string runSlurm(const std::vector<std::string>& args)
{
    const ProgramResult r = runProgram(args);
    if (r.status != 0) {
        throw Error(args[0] + " failed (exit " + std::to_string(r.status) + "): " +
                    trimmed(r.err.empty() ? r.out : r.err));
    }
    return r.out;
}

std::string joined(const std::set<std::string>& words)
{
    std::string text;
    for (const std::string& w : words) text += (text.empty() ? "" : ", ") + w;
    return text;
}

std::string absolutePath(const std::string& path)
{
    return fs::absolute(fs::path(path)).lexically_normal().string();
}

std::string selfExecutable()
{
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (ec) throw IoError("cannot find the hamilton executable (/proc/self/exe): " + ec.message());
    return self.string();
}

/// Writes `text` to `path` atomically, with permissions `mode`.
void writeTextFile(const std::string& path, const std::string& text, mode_t mode = 0644)
{
    AtomicOutput out(path);
    {
        std::ofstream file(out.temporaryPath(), std::ios::binary);
        file << text;
        if (!file.flush()) throw IoError("cannot write " + path);
    }
    if (::chmod(out.temporaryPath().c_str(), mode) != 0) {
        throw IoError("cannot make " + path + " executable: " + std::strerror(errno));
    }
    out.commit();
}

/// The options both subcommands share.
struct SequenceOptions {
    std::string scene;
    std::string frames;
    std::string output;
    std::string vdb;
    std::vector<std::string> overrides;
};

void addSequenceOptions(CLI::App* app, SequenceOptions& o)
{
    app->add_option("SCENE", o.scene, "the scene file (TOML)")->required();
    app->add_option("--frames", o.frames, "frame list, e.g. 1-1000 or 1-120x2 (default: the scene's animation)");
    app->add_option("--output", o.output, "EXR frame pattern, e.g. out/julia.####.exr")->required();
    app->add_option("--vdb", o.vdb, "VDB frame pattern, as for hamilton render (default: the scene's output.vdb)");
    app->add_option("--set", o.overrides, "override a scene parameter, key=value (repeatable)");
}

struct Sequence {
    Scene scene;
    std::string hash;
    std::vector<int> frames;
    std::string frameText;  ///< the frame list as passed on (compact)
    std::string output;     ///< the EXR pattern, absolute
    std::string vdb;        ///< the VDB pattern, absolute; "" for none
};

Sequence loadSequence(const SequenceOptions& o)
{
    Sequence s;
    s.scene = loadScene(o.scene, o.overrides);
    s.hash = sceneHash(s.scene);
    s.frames = o.frames.empty() ? defaultFrames(s.scene) : parseFrameList(o.frames);
    s.frameText = o.frames.empty() ? farm::formatFrameList(s.frames) : o.frames;
    s.output = absolutePath(o.output);
    // A VDB pattern in the scene file is written (and required by --resume) too.
    const std::string sceneVdb = evaluateFrame(s.scene, s.frames.front()).output.vdb;
    s.vdb = !o.vdb.empty() ? absolutePath(o.vdb) : sceneVdb.empty() ? "" : absolutePath(sceneVdb);
    return s;
}

/// Seconds per frame from file mtimes: within a chunk one task renders the frames one
/// after another, so the interval between consecutive frames' files is one frame's
/// time (the first frame of a chunk also loads the scene; it is left out).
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

int runStatus(const SequenceOptions& o, const std::string& summaryPath, int chunk)
{
    const Sequence seq = loadSequence(o);
    const std::string& output = seq.output;
    const farm::SequenceStatus status = farm::exrSequenceStatus(output, seq.frames, seq.hash, seq.vdb);
    std::cout << status;
    if (!summaryPath.empty()) {
        // Whole frames (volume build, render, write) from file mtimes; the renderer's
        // own time from the EXR headers when they record it.
        const std::set<int> done(status.done.begin(), status.done.end());
        const auto chunks = farm::chunkFrames(seq.frames, std::max(chunk, 1));
        std::string timing = farm::timingLine("time_per_frame", mtimeIntervals(output, chunks, done),
                                      "build, render and write: file mtimes of consecutive frames within a chunk");
        std::vector<double> seconds;
        for (int f : status.done) {
            if (auto t = farm::exrRenderSeconds(expandFramePattern(output, f))) seconds.push_back(*t);
        }
        if (!seconds.empty()) {
            timing += farm::timingLine("render_time_per_frame", seconds, "ray marching and shading: EXR attribute "
                                                                 "hamilton:render_seconds");
        }
        std::ostringstream text;
        std::vector<int> failed = status.missing;
        failed.insert(failed.end(), status.incomplete.begin(), status.incomplete.end());
        std::sort(failed.begin(), failed.end());
        text << "scene: " << absolutePath(o.scene) << "\n"
             << "scene_hash: " << seq.hash << "\n"
             << "output: " << output << "\n"
             << status << "failed: " << (failed.empty() ? "none" : farm::formatFrameList(failed)) << "\n"
             << "complete: " << (status.isComplete() ? "yes" : "no") << "\n"
             << timing;
        writeTextFile(absolutePath(summaryPath), text.str());
        std::cerr << "hamilton: farm: wrote " << summaryPath << "\n";
    }
    return status.isComplete() ? 0 : 1;
}

struct SlurmOptions {
    int chunk = 10;
    std::string partition;
    int cpusPerTask = 1;
    int maxRunning = 0;
    std::string script;
    std::string summary;
    bool submit = false;
};

int runSlurmCommand(const SequenceOptions& o, const SlurmOptions& so)
{
    farm::checkCounts(so.chunk, so.cpusPerTask);
    const Sequence seq = loadSequence(o);

    farm::SlurmRequest r;
    r.hamilton = selfExecutable();
    r.scene = absolutePath(o.scene);
    r.output = seq.output;
    r.vdb = o.vdb.empty() ? "" : seq.vdb;  // a scene's own output.vdb needs no option
    r.overrides = o.overrides;
    r.frames = seq.frameText;
    r.chunks = farm::chunkFrames(seq.frames, so.chunk);
    r.partition = so.partition;
    r.cpusPerTask = so.cpusPerTask;
    r.maxRunning = so.maxRunning;
    r.jobName = farm::jobNameFor(r, so.chunk);
    const fs::path outDir = fs::path(r.output).parent_path();
    r.logDir = (outDir / "logs").string();
    r.summary = so.summary.empty() ? (outDir / "logs" / (r.jobName + ".summary.txt")).string()
                                   : absolutePath(so.summary);
    const std::string scriptPath =
        so.script.empty() ? (outDir / "farm" / (r.jobName + ".sh")).string() : absolutePath(so.script);
    std::string summaryScriptPath = scriptPath;
    if (summaryScriptPath.size() > 3 && summaryScriptPath.compare(summaryScriptPath.size() - 3, 3, ".sh") == 0)
        summaryScriptPath.resize(summaryScriptPath.size() - 3);
    summaryScriptPath += ".summary.sh";

    // Refuse what the cluster cannot run, before anything is written or submitted.
    const ProgramResult sinfo = [&] {
        try {
            return runProgram({"sinfo", "-h", "-N", "-o", "%P %c"});
        } catch (const IoError&) {
            if (so.submit) throw;
            return ProgramResult{};
        }
    }();
    if (sinfo.status == 0) {
        farm::checkRequest(so.chunk, so.cpusPerTask, so.partition, farm::parseSinfo(sinfo.out));
    } else if (so.submit) {
        throw Error("sinfo failed (exit " + std::to_string(sinfo.status) + "): " + trimmed(sinfo.err));
    } else {
        std::cerr << "hamilton: farm: no Slurm cluster answers here; the request is not checked against one\n";
    }

    // What is left to do: chunks with a frame not done, less those still queued or
    // running under this request's job name.
    const farm::SequenceStatus status = farm::exrSequenceStatus(r.output, seq.frames, seq.hash, seq.vdb);
    std::vector<int> todo = farm::chunksToRender(r.chunks, status);
    std::set<std::string> earlierJobs;
    if (sinfo.status == 0) {
        const std::string queued = runSlurm({"squeue", "-h", "-r", "-n", r.jobName, "-t",
                                             "pending,running,suspended,configuring,completing", "-o", "%F %K"});
        std::set<int> inFlight;
        for (const farm::QueuedTask& t : farm::parseSqueueTasks(queued)) {
            inFlight.insert(t.index);
            earlierJobs.insert(t.arrayJobId);
        }
        std::vector<int> rest;
        for (int i : todo) {
            if (inFlight.count(i)) continue;
            rest.push_back(i);
        }
        if (rest.size() != todo.size()) {
            std::cerr << "hamilton: farm: " << todo.size() - rest.size()
                      << " chunk(s) with missing frames are still queued or running (job "
                      << joined(earlierJobs) << "); not submitted again\n";
        }
        todo = rest;
    }
    std::cerr << "hamilton: farm: " << status.done.size() << " of " << status.total() << " frames done; "
              << todo.size() << " of " << r.chunks.size() << " chunks to render\n";
    if (todo.empty()) {
        std::cerr << "hamilton: farm: nothing to submit\n";
        return 0;
    }
    r.submit = todo;

    createDirectories(r.logDir);  // sbatch does not create --output's directory
    writeTextFile(scriptPath, farm::arrayScript(r), 0755);
    writeTextFile(summaryScriptPath, farm::summaryScript(r), 0755);
    const std::vector<std::string> earlier(earlierJobs.begin(), earlierJobs.end());

    if (!so.submit) {
        std::string dependencyArgs;
        for (const std::string& a : farm::summarySbatchArguments(farm::summaryDependency("$jobid", earlier),
                                                                 summaryScriptPath)) {
            dependencyArgs += " " + (a.find("$jobid") != std::string::npos ? "\"" + a + "\"" : farm::shellQuote(a));
        }
        std::cout << scriptPath << "\n"
                  << summaryScriptPath << "\n"
                  << "jobid=$(sbatch --parsable " << farm::shellQuote(scriptPath) << ") && sbatch"
                  << dependencyArgs << "\n";
        return 0;
    }
    const std::string arrayJob = farm::parseSbatchJobId(runSlurm({"sbatch", "--parsable", scriptPath}));
    std::vector<std::string> args{"sbatch"};
    for (const std::string& a :
         farm::summarySbatchArguments(farm::summaryDependency(arrayJob, earlier), summaryScriptPath))
        args.push_back(a);
    const std::string summaryJob = farm::parseSbatchJobId(runSlurm(args));
    std::cerr << "hamilton: farm: submitted array job " << arrayJob << " (tasks "
              << farm::arraySpec(r.submit, r.maxRunning) << ", logs in " << r.logDir << ") and summary job "
              << summaryJob << " (writes " << r.summary << ")\n";
    std::cout << "array_job: " << arrayJob << "\n"
              << "array_tasks: " << farm::arraySpec(r.submit) << "\n"
              << "summary_job: " << summaryJob << "\n"
              << "script: " << scriptPath << "\n";
    return 0;
}

} // namespace

int runFarm(int argc, char** argv)
{
    CLI::App app(kDescription, "hamilton farm");
    app.require_subcommand(1);
    SequenceOptions slurmSeq, statusSeq;
    SlurmOptions so;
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
