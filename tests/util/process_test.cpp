// Running a child process without a shell (util/process.h).

#include "util/process.h"

#include "util/error.h"

#include <gtest/gtest.h>

#include <filesystem>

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
