// `hamilton farm slurm` as steps (farm/submit.h), with a stand-in for sinfo,
// squeue and sbatch: what is checked, what is left to render, what is submitted.
// tests/farm/slurm_cluster_test.sh runs the same on a real Slurm.

#include "farm/submit.h"

#include "util/error.h"
#include "util/frames.h"
#include "render/framebuffer.h"
#include "render/exr_output.h"
#include "render/renderer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

namespace hamilton::farm {
namespace {

namespace fs = std::filesystem;

/// Answers each program by name from a table, and records the calls.
struct FakeSlurm {
    std::map<std::string, std::vector<ProgramResult>> answers;  ///< program → answers, in call order
    std::vector<std::vector<std::string>> calls;

    ProgramRunner runner()
    {
        return [this](const std::vector<std::string>& args) {
            calls.push_back(args);
            std::vector<ProgramResult>& queue = answers[args[0]];
            if (queue.empty()) throw IoError("cannot run " + args[0] + ": No such file or directory");
            ProgramResult r = queue.front();
            queue.erase(queue.begin());
            return r;
        };
    }
};

class FarmSubmit : public ::testing::Test {
protected:
    void SetUp() override
    {
        mDir = fs::temp_directory_path() / ("hamilton_farm_submit_" + std::to_string(::getpid()));
        fs::remove_all(mDir);
        fs::create_directories(mDir);
        mRequest.scene = std::string(HAMILTON_SOURCE_DIR) + "/scenes/slice-sweep.toml";
        mRequest.frames = "1-30";
        mRequest.output = (mDir / "out" / "f.####.exr").string();
        mRequest.overrides = {"render.width=8", "render.height=6"};
        mOptions.chunk = 10;
        mOptions.cpusPerTask = 2;
    }
    void TearDown() override { fs::remove_all(mDir); }

    /// Writes frames `frames` as complete EXRs of the request's scene.
    void renderDone(const std::vector<int>& frames)
    {
        // At the scene's size: a frame of another size is not the scene's frame.
        const Sequence seq = loadSequence(mRequest);
        const render::Framebuffer picture(seq.scene.base.render.width, seq.scene.base.render.height);
        for (int f : frames)
            render::writeExr(expandFramePattern(seq.output, f), picture,
                             {{"scene_hash", seq.hash}, {"render_mode", "volume"}}, f);
    }

    fs::path mDir;
    SequenceRequest mRequest;
    SlurmOptions mOptions;
};

TEST_F(FarmSubmit, PlansTheChunksNotDoneAndNotInFlight)
{
    renderDone(parseFrameList("11-20"));  // chunk 1 is done
    FakeSlurm slurm;
    slurm.answers["sinfo"] = {{0, "debug* 4\ndebug* 8\n", ""}};
    slurm.answers["squeue"] = {{0, "77 2\nN/A 0\n", ""}};  // chunk 2 still runs under job 77
    const SubmissionPlan plan = planSubmission(mRequest, mOptions, slurm.runner());

    EXPECT_TRUE(plan.clusterChecked);
    EXPECT_EQ(plan.request.submit, std::vector<int>{0});
    EXPECT_EQ(plan.inFlight, 1u);
    EXPECT_EQ(plan.earlierJobs, std::vector<std::string>{"77"});
    EXPECT_EQ(plan.status.done.size(), 10u);
    EXPECT_EQ(plan.request.chunks.size(), 3u);
    EXPECT_EQ(plan.request.scene, mRequest.scene);
    EXPECT_EQ(plan.request.frames, "1-30");
    const std::string out = (mDir / "out").string();
    EXPECT_EQ(plan.request.logDir, out + "/logs");
    EXPECT_EQ(plan.request.summary, out + "/logs/" + plan.request.jobName + ".summary.txt");
    EXPECT_EQ(plan.scriptPath, out + "/farm/" + plan.request.jobName + ".sh");
    EXPECT_EQ(plan.summaryScriptPath, out + "/farm/" + plan.request.jobName + ".summary.sh");
    ASSERT_EQ(slurm.calls.size(), 2u);
    EXPECT_EQ(slurm.calls[0], (std::vector<std::string>{"sinfo", "-h", "-N", "-o", "%P %c"}));
    EXPECT_EQ(slurm.calls[1][0], "squeue");
    EXPECT_EQ(slurm.calls[1][4], plan.request.jobName);
}

TEST_F(FarmSubmit, WithoutAClusterOnlySubmitFails)
{
    FakeSlurm slurm;  // no sinfo here
    const SubmissionPlan plan = planSubmission(mRequest, mOptions, slurm.runner());
    EXPECT_FALSE(plan.clusterChecked);
    EXPECT_EQ(plan.request.submit, (std::vector<int>{0, 1, 2}));
    EXPECT_EQ(slurm.calls.size(), 1u);  // squeue is not asked

    mOptions.submit = true;
    try {
        planSubmission(mRequest, mOptions, slurm.runner());
        FAIL() << "no IoError";
    } catch (const IoError& e) {
        EXPECT_EQ(std::string(e.what()), "cannot run sinfo: No such file or directory (is Slurm's client, "
                                         "Debian package slurm-client, installed?)");
    }
    slurm.answers["sinfo"] = {{1, "", "slurm_load_partitions: Unable to contact slurm controller\n"}};
    try {
        planSubmission(mRequest, mOptions, slurm.runner());
        FAIL() << "no Error";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()),
                  "sinfo failed (exit 1): slurm_load_partitions: Unable to contact slurm controller");
    }
}

TEST_F(FarmSubmit, RefusesWhatTheClusterCannotRunBeforeAskingSqueue)
{
    FakeSlurm slurm;
    slurm.answers["sinfo"] = {{0, "debug* 1\n", ""}};
    try {
        planSubmission(mRequest, mOptions, slurm.runner());
        FAIL() << "no ValueError";
    } catch (const ValueError& e) {
        EXPECT_EQ(std::string(e.what()), "--cpus-per-task 2 exceeds every node of partition 'debug' (at most 1 "
                                         "CPUs): Slurm would leave the job pending forever");
    }
    EXPECT_EQ(slurm.calls.size(), 1u);
    mOptions.chunk = 0;
    EXPECT_THROW(planSubmission(mRequest, mOptions, slurm.runner()), ValueError);
    EXPECT_EQ(slurm.calls.size(), 1u);  // refused before sinfo
}

TEST_F(FarmSubmit, WritesSubmitsAndPrintsTheCommand)
{
    FakeSlurm slurm;
    slurm.answers["sinfo"] = {{0, "debug* 4\n", ""}};
    slurm.answers["squeue"] = {{0, "77 2\n", ""}};
    const SubmissionPlan plan = planSubmission(mRequest, mOptions, slurm.runner());
    writeScripts(plan);
    EXPECT_TRUE(fs::is_directory(plan.request.logDir));
    for (const std::string& script : {plan.scriptPath, plan.summaryScriptPath}) {
        ASSERT_TRUE(fs::exists(script)) << script;
        EXPECT_NE(fs::status(script).permissions() & fs::perms::owner_exec, fs::perms::none) << script;
    }
    std::ifstream in(plan.scriptPath);
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_NE(text.str().find("#SBATCH --array=0-1\n"), std::string::npos) << text.str();

    EXPECT_EQ(manualSubmitCommand(plan), "jobid=$(sbatch --parsable " + plan.scriptPath +
                                             ") && sbatch --parsable \"--dependency=afterok:$jobid,afterany:77\" "
                                             "--kill-on-invalid-dep=yes " +
                                             plan.summaryScriptPath);

    slurm.answers["sbatch"] = {{0, "101\n", ""}, {0, "102;cluster\n", ""}};
    const SubmittedJobs jobs = submitJobs(plan, slurm.runner());
    EXPECT_EQ(jobs.arrayJob, "101");
    EXPECT_EQ(jobs.summaryJob, "102");
    ASSERT_EQ(slurm.calls.size(), 4u);
    EXPECT_EQ(slurm.calls[2], (std::vector<std::string>{"sbatch", "--parsable", plan.scriptPath}));
    EXPECT_EQ(slurm.calls[3], (std::vector<std::string>{"sbatch", "--parsable", "--dependency=afterok:101,afterany:77",
                                                        "--kill-on-invalid-dep=yes", plan.summaryScriptPath}));

    slurm.answers["sbatch"] = {{1, "", "sbatch: error: Batch job submission failed\n"}};
    try {
        submitJobs(plan, slurm.runner());
        FAIL() << "no Error";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()), "sbatch failed (exit 1): sbatch: error: Batch job submission failed");
    }
}

} // namespace
} // namespace hamilton::farm
