// Chunking, the job-array and summary scripts, and the checks and parsers of
// `hamilton farm slurm` (src/farm/slurm.h). The scripts run on a real Slurm in
// tests/farm/slurm_cluster_test.sh.

#include "util/error.h"
#include "farm/slurm.h"
#include "util/frames.h"

#include <gtest/gtest.h>

#include <functional>
#include <utility>
#include <vector>
#include <sstream>

namespace hamilton::farm {
namespace {

std::string messageOf(const std::function<void()>& f)
{
    try {
        f();
    } catch (const ValueError& e) {
        return e.what();
    }
    return "(no ValueError)";
}

TEST(FarmFrameList, CompactAndReadBackByParseFrameList)
{
    EXPECT_EQ(formatFrameList({1, 2, 3, 7}), "1-3,7");
    EXPECT_EQ(formatFrameList({1, 3, 5, 7, 20}), "1-7x2,20");
    EXPECT_EQ(formatFrameList({4, 5}), "4-5");
    EXPECT_EQ(formatFrameList({1, 3}), "1,3");
    EXPECT_EQ(formatFrameList({9}), "9");
    EXPECT_EQ(formatFrameList({}), "");
    EXPECT_EQ(formatFrameList({5, 4, 3}), "5,4,3");
    EXPECT_EQ(formatFrameList({-3, -2, -1, 0}), "-3-0");
    for (const char* text : {"1-120x2,200", "7,1-5", "-5--1,3", "1-1000", "10,20,30,31"}) {
        const std::vector<int> frames = parseFrameList(text);
        EXPECT_EQ(parseFrameList(formatFrameList(frames)), frames) << text;
    }
}

TEST(FarmChunks, ConsecutiveRunsInRequestOrder)
{
    const auto chunks = chunkFrames(parseFrameList("1-10"), 3);
    ASSERT_EQ(chunks.size(), 4u);
    EXPECT_EQ(chunks[0], (std::vector<int>{1, 2, 3}));
    EXPECT_EQ(chunks[3], (std::vector<int>{10}));
    EXPECT_EQ(chunkFrames(parseFrameList("1-120x2"), 10).size(), 6u);
    EXPECT_EQ(chunkFrames({5}, 100), (std::vector<std::vector<int>>{{5}}));
    EXPECT_EQ(messageOf([] { chunkFrames({1, 2}, 0); }), "--chunk must be at least 1 (got 0)");
    EXPECT_EQ(messageOf([] { chunkFrames({}, 2); }), "no frames to render");
}

TEST(FarmArraySpec, RunsSinglesAndThrottle)
{
    EXPECT_EQ(arraySpec({0, 1, 2, 3}), "0-3");
    EXPECT_EQ(arraySpec({0, 1, 2, 3}, 2), "0-3%2");
    EXPECT_EQ(arraySpec({1, 4, 5, 6, 9}), "1,4-6,9");
    // Slurm's --array takes no step notation from us: 0,2,4 stays a list.
    EXPECT_EQ(arraySpec({0, 2, 4}), "0,2,4");
    EXPECT_EQ(messageOf([] { arraySpec({}); }), "no array tasks to submit");
}

TEST(FarmShell, Quoting)
{
    EXPECT_EQ(shellQuote("/a/b.toml"), "/a/b.toml");
    EXPECT_EQ(shellQuote("render.width=64"), "render.width=64");
    EXPECT_EQ(shellQuote("out/a.####.exr"), "'out/a.####.exr'");
    EXPECT_EQ(shellQuote("it's"), "'it'\\''s'");
    EXPECT_EQ(shellQuote(""), "''");
    EXPECT_EQ(shellQuote("a b"), "'a b'");
}

SlurmRequest request()
{
    SlurmRequest r;
    r.hamilton = "/opt/hamilton/bin/hamilton";
    r.scene = "/scenes/slice sweep.toml";
    r.output = "/renders/sweep/frame.####.exr";
    r.overrides = {"render.width=64", "output.image=\"x.exr\""};
    r.frames = "1-8";
    r.chunks = chunkFrames(parseFrameList(r.frames), 3);
    r.submit = {0, 1, 2};
    r.jobName = jobNameFor(r, 3);
    r.cpusPerTask = 2;
    r.logDir = "/renders/sweep/logs";
    r.summary = "/renders/sweep/logs/summary.txt";
    return r;
}

TEST(FarmScript, ArrayIndicesMapToChunks)
{
    SlurmRequest r = request();
    EXPECT_EQ(r.jobName.substr(0, 21), "hamilton-slice_sweep-");
    EXPECT_EQ(r.jobName.size(), 21u + 8u);
    const std::string script = arrayScript(r);
    const std::string expected =
        "#!/bin/bash\n"
        "# Written by `hamilton farm slurm`: array task i renders chunk i of the frames\n"
        "# with --resume. Run the same command again to submit only the chunks that\n"
        "# still have missing or incomplete frames.\n"
        "#SBATCH --job-name=" + r.jobName + "\n"
        "#SBATCH --array=0-2\n"
        "#SBATCH --ntasks=1\n"
        "#SBATCH --cpus-per-task=2\n"
        "#SBATCH --output=/renders/sweep/logs/%A_%a.log\n"
        "set -euo pipefail\n"
        "chunks=(\n"
        "  [0]=1-3\n"
        "  [1]=4-6\n"
        "  [2]=7-8\n"
        ")\n"
        "frames=${chunks[$SLURM_ARRAY_TASK_ID]}\n"
        "echo \"hamilton farm: task $SLURM_ARRAY_TASK_ID of job $SLURM_ARRAY_JOB_ID renders frames $frames on "
        "$(hostname)\" >&2\n"
        "exec /opt/hamilton/bin/hamilton render '/scenes/slice sweep.toml' --frames \"$frames\" "
        "--output '/renders/sweep/frame.####.exr' --set render.width=64 --set 'output.image=\"x.exr\"' "
        "--resume --threads \"${SLURM_CPUS_PER_TASK:-1}\"\n";
    EXPECT_EQ(script, expected);
}

TEST(FarmScript, RerunSubmitsOnlyTheGivenIndicesWithPartitionVdbAndThrottle)
{
    SlurmRequest r = request();
    r.submit = {1};
    r.partition = "render";
    r.maxRunning = 4;
    r.vdb = "/renders/sweep/vol.####.vdb";
    const std::string script = arrayScript(r);
    EXPECT_NE(script.find("#SBATCH --array=1%4\n"), std::string::npos) << script;
    EXPECT_NE(script.find("#SBATCH --partition=render\n"), std::string::npos) << script;
    // Every chunk stays in the table, so index 1 still means frames 4-6.
    EXPECT_NE(script.find("  [0]=1-3\n  [1]=4-6\n  [2]=7-8\n"), std::string::npos) << script;
    EXPECT_NE(script.find(" --vdb '/renders/sweep/vol.####.vdb' "), std::string::npos) << script;
}

TEST(FarmScript, ControlCharactersAreRefusedAndDirectivesQuoted)
{
    // A newline in the output directory or the partition ended the #SBATCH comment
    // and ran the next line as a command; a space cut the directive short.
    for (const auto& [field, value] :
         std::vector<std::pair<std::string, std::string>>{{"output", "/r/dir\ntouch pwned\n/f.####.exr"},
                                                           {"partition", "render\nid>x"},
                                                           {"set", "render.width=64\r"}}) {
        SlurmRequest r = request();
        if (field == "output") r.output = r.logDir = value;
        if (field == "partition") r.partition = value;
        if (field == "set") r.overrides = {value};
        try {
            arrayScript(r);
            ADD_FAILURE() << field << " was accepted";
        } catch (const ValueError& e) {
            const std::string what = e.what();
            EXPECT_NE(what.find("holds the control character 0x"), std::string::npos) << what;
            EXPECT_EQ(what.find('\n'), std::string::npos) << "the message prints it raw: " << what;
        }
        EXPECT_THROW(summaryScript(r), ValueError) << field;
    }
    SlurmRequest r = request();
    r.partition = "render x";
    r.logDir = "/renders/my shots/it's \"q\"#1/logs";
    const std::string script = arrayScript(r);
    EXPECT_NE(script.find("#SBATCH --output=\"/renders/my shots/it's \\\"q\\\"#1/logs/%A_%a.log\"\n"),
              std::string::npos) << script;
    EXPECT_NE(script.find("#SBATCH --partition=\"render x\"\n"), std::string::npos) << script;
    EXPECT_NE(summaryScript(r).find("#SBATCH --output=\"/renders/my shots/it's \\\"q\\\"#1/logs/%j.summary.log\"\n"),
              std::string::npos);
    EXPECT_EQ(directiveQuote("/a/b/%A_%a.log"), "/a/b/%A_%a.log");
    EXPECT_EQ(directiveQuote("a\\b"), "\"a\\\\b\"");
}

TEST(FarmScript, SummaryJobAndItsDependency)
{
    const SlurmRequest r = request();
    const std::string expected =
        "#!/bin/bash\n"
        "# Written by `hamilton farm slurm`: runs after the array and checks that every\n"
        "# frame is complete; writes the summary and fails when frames are missing.\n"
        "#SBATCH --job-name=" + r.jobName + "-summary\n"
        "#SBATCH --ntasks=1\n"
        "#SBATCH --cpus-per-task=1\n"
        "#SBATCH --output=/renders/sweep/logs/%j.summary.log\n"
        "set -euo pipefail\n"
        "exec /opt/hamilton/bin/hamilton farm status '/scenes/slice sweep.toml' --frames 1-8 "
        "--output '/renders/sweep/frame.####.exr' --set render.width=64 --set 'output.image=\"x.exr\"' "
        "--chunk 3 --summary /renders/sweep/logs/summary.txt\n";
    EXPECT_EQ(summaryScript(r), expected);
    EXPECT_EQ(summaryDependency("42", {}), "afterok:42");
    EXPECT_EQ(summaryDependency("42", {"40", "41"}), "afterok:42,afterany:40,afterany:41");
    EXPECT_EQ(summarySbatchArguments("afterok:42", "/r/s.sh"),
              (std::vector<std::string>{"--parsable", "--dependency=afterok:42", "--kill-on-invalid-dep=yes",
                                        "/r/s.sh"}));
}

TEST(FarmScript, JobNameDependsOnTheRequest)
{
    SlurmRequest a = request(), b = request();
    EXPECT_EQ(jobNameFor(a, 3), jobNameFor(b, 3));
    EXPECT_NE(jobNameFor(a, 3), jobNameFor(a, 4));
    b.overrides.push_back("fractal.slice=0.1");
    EXPECT_NE(jobNameFor(a, 3), jobNameFor(b, 3));
}

TEST(FarmCluster, SinfoAndRefusals)
{
    const ClusterInfo c = parseSinfo("debug* 2\nbig 64\nbig 16\n");
    EXPECT_EQ(c.defaultPartition, "debug");
    EXPECT_EQ(c.maxCpusPerNode.at("debug"), 2);
    EXPECT_EQ(c.maxCpusPerNode.at("big"), 64);
    EXPECT_NO_THROW(checkRequest(10, 2, "", c));
    EXPECT_NO_THROW(checkRequest(10, 64, "big", c));
    EXPECT_EQ(messageOf([&] { checkRequest(10, 3, "", c); }),
              "--cpus-per-task 3 exceeds every node of partition 'debug' (at most 2 CPUs): "
              "Slurm would leave the job pending forever");
    EXPECT_EQ(messageOf([&] { checkRequest(10, 1, "gpu", c); }),
              "unknown Slurm partition 'gpu' (partitions: big, debug)");
    EXPECT_EQ(messageOf([&] { checkRequest(0, 1, "", c); }), "--chunk must be at least 1 (got 0)");
    EXPECT_EQ(messageOf([&] { checkRequest(1, 0, "", c); }), "--cpus-per-task must be at least 1 (got 0)");
    EXPECT_EQ(messageOf([&] { checkRequest(1, 1, "", parseSinfo("a 2\n")); }),
              "the Slurm cluster has no default partition: choose one with --partition (a)");
    EXPECT_EQ(messageOf([&] { checkRequest(1, 1, "", parseSinfo("")); }),
              "the Slurm cluster has no partitions with nodes");
    EXPECT_EQ(messageOf([] { parseSinfo("debug* two\n"); }),
              "unexpected line from sinfo: 'debug* two' (expected: PARTITION CPUS)");
}

TEST(FarmSlurmAnswers, JobIdsAndQueuedTasks)
{
    EXPECT_EQ(parseSbatchJobId("Submitted batch job 17\n"), "17");
    EXPECT_EQ(parseSbatchJobId("17\n"), "17");
    EXPECT_EQ(parseSbatchJobId("17;cluster\n"), "17");
    EXPECT_EQ(messageOf([] { parseSbatchJobId("sbatch: error: invalid partition\n"); }),
              "no job id in sbatch's answer: 'sbatch: error: invalid partition\n'");
    const auto tasks = parseSqueueTasks("12 0\n12 3\n15 N/A\n");
    ASSERT_EQ(tasks.size(), 2u);
    EXPECT_EQ(tasks[1].arrayJobId, "12");
    EXPECT_EQ(tasks[1].index, 3);
}

TEST(FarmStatus, CountsListsAndChunksToRender)
{
    const std::vector<int> frames = parseFrameList("1-12");
    const SequenceStatus s = sequenceStatus(frames, [](int f) {
        if (f >= 4 && f <= 6) return FrameState::Missing;
        if (f == 8) return FrameState::Incomplete;
        return FrameState::Done;
    });
    EXPECT_FALSE(s.isComplete());
    EXPECT_EQ(s.total(), 12u);
    std::ostringstream os;
    os << s;
    EXPECT_EQ(os.str(), "frames: 12 (1-12)\ndone: 8 (1-3,7,9-12)\nmissing: 3 (4-6)\nincomplete: 1 (8)\n");
    EXPECT_EQ(chunksToRender(chunkFrames(frames, 3), s), (std::vector<int>{1, 2}));
    const SequenceStatus all = sequenceStatus(frames, [](int) { return FrameState::Done; });
    EXPECT_TRUE(all.isComplete());
    EXPECT_TRUE(chunksToRender(chunkFrames(frames, 3), all).empty());
    EXPECT_STREQ(frameStateName(FrameState::Incomplete), "incomplete");
}

TEST(FarmStatus, TimingLine)
{
    // The median is the middle value of the sorted samples (odd count), or the mean
    // of the two middle ones (even count): {1, 2, 3, 10} → (2 + 3) / 2.
    EXPECT_EQ(timingLine("time_per_frame", {3.0, 1.0, 2.0, 10.0}, "mtimes"),
              "time_per_frame: median 2.500 s, mean 4.000 s, min 1.000 s, max 10.000 s over 4 frames (mtimes)\n");
    EXPECT_EQ(timingLine("time_per_frame", {3.0, 1.0, 10.0}, "mtimes"),
              "time_per_frame: median 3.000 s, mean 4.667 s, min 1.000 s, max 10.000 s over 3 frames (mtimes)\n");
    EXPECT_EQ(timingLine("time_per_frame", {}, "mtimes"), "time_per_frame: unknown (mtimes: no samples)\n");
}

} // namespace
} // namespace hamilton::farm
