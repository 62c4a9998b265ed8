// Running a child process without a shell (util/process.h).

#include "util/process.h"

#include "util/error.h"
#include "util/interrupt.h"

#include <gtest/gtest.h>

#include <cerrno>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <thread>

#include <unistd.h>

namespace hamilton {
namespace {

TEST(RunProgram, CapturesStdoutStderrAndTheExitCode)
{
    const ProgramResult r = runProgram({"sh", "-c", "echo out; echo err >&2; exit 3"});
    EXPECT_EQ(r.status, 3);
    EXPECT_EQ(r.out, "out\n");
    EXPECT_EQ(r.err, "err\n");
}

TEST(RunProgram, ReadsBothPipesPastTheirBuffers)
{
    // 200 KB on each stream: more than a pipe holds, so both must be drained at once.
    const ProgramResult r = runProgram(
        {"sh", "-c", "head -c 200000 /dev/zero; head -c 200000 /dev/zero >&2"});
    EXPECT_EQ(r.status, 0);
    EXPECT_EQ(r.out.size(), 200000u);
    EXPECT_EQ(r.err.size(), 200000u);
}

TEST(RunProgram, StdinIsEmptyAndASignalGives128PlusItsNumber)
{
    EXPECT_EQ(runProgram({"cat"}).out, "");
    EXPECT_EQ(runProgram({"sh", "-c", "kill -9 $$"}).status, 128 + 9);
}

TEST(RunProgram, AMissingProgramThrowsIoError)
{
    try {
        runProgram({"hamilton-no-such-program"});
        FAIL() << "no IoError";
    } catch (const IoError& e) {
        EXPECT_EQ(std::string(e.what()), "cannot run hamilton-no-such-program: No such file or directory");
    }
}

/// Runs `script` (sh) under runStoppableProgram, which it must write its pid to
/// PIDFILE (given as $1) before it waits; stops it through a StopFlag once the
/// file is there. Returns the child's pid; the run must end in Interrupted.
long stopWhenStarted(const std::string& script, const std::string& name)
{
    const std::string pidFile = (std::filesystem::temp_directory_path() / name).string();
    std::filesystem::remove(pidFile);
    StopFlag flag;
    std::thread stopper([&] {
        for (int i = 0; i < 6000 && !std::filesystem::exists(pidFile); ++i) ::usleep(10000);
        flag.stop();
    });
    bool interrupted = false;
    try {
        runStoppableProgram({"sh", "-c", script, "sh", pidFile}, flag);
    } catch (const Interrupted& e) {
        interrupted = true;
        EXPECT_EQ(e.signal(), 0);  // a StopFlag, not a signal
    }
    stopper.join();
    EXPECT_TRUE(interrupted);
    long pid = 0;
    std::ifstream(pidFile) >> pid;
    std::filesystem::remove(pidFile);
    return pid;
}

TEST(RunStoppableProgram, AStopEndsTheChildBeforeItThrows)
{
    const long pid = stopWhenStarted("echo $$ > \"$1.new\" && mv \"$1.new\" \"$1\" && exec sleep 600", "stop_child.pid");
    ASSERT_GT(pid, 0);
    // Waited for, so gone: not even a zombie is left.
    EXPECT_EQ(::kill(pid_t(pid), 0), -1);
    EXPECT_EQ(errno, ESRCH);
}

TEST(RunStoppableProgram, AChildThatIgnoresSigtermIsKilled)
{
    const long pid = stopWhenStarted("trap '' TERM; echo $$ > \"$1.new\" && mv \"$1.new\" \"$1\" && exec sleep 600",
                                     "stop_stubborn.pid");
    ASSERT_GT(pid, 0);
    EXPECT_EQ(::kill(pid_t(pid), 0), -1);
    EXPECT_EQ(errno, ESRCH);
}

TEST(RunStoppableProgram, UnstoppedItReturnsAsRunProgramDoes)
{
    const NullInterrupter never;
    const ProgramResult r = runStoppableProgram({"sh", "-c", "echo out; echo err >&2; exit 3"}, never);
    EXPECT_EQ(r.status, 3);
    EXPECT_EQ(r.out, "out\n");
    EXPECT_EQ(r.err, "err\n");
}

TEST(SelfExecutable, IsThisTestProgram)
{
    const std::filesystem::path self = selfExecutable();
    EXPECT_TRUE(self.is_absolute());
    EXPECT_EQ(self.filename(), "util_process_test");
}

} // namespace
} // namespace hamilton

TEST(KeepUntilExit, WhatIsKeptIsNeverFreed)
{
    // The command line leaves its last volume to the exit: the memory must stay
    // alive (and reachable) after its last owner lets go.
    bool freed = false;
    auto memory = std::shared_ptr<int>(new int(42), [&freed](int* p) {
        freed = true;
        delete p;
    });
    const std::weak_ptr<int> watch = memory;
    hamilton::keepUntilExit(std::move(memory));
    EXPECT_FALSE(freed);
    ASSERT_FALSE(watch.expired());
    EXPECT_EQ(*watch.lock(), 42);
}
