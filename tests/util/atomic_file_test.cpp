#include "util/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace hamilton {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const char* name)
{
    fs::path dir = fs::path(HAMILTON_BINARY_DIR) / "tests" / "scratch" / name;
    fs::remove_all(dir);
    return dir;
}

TEST(AtomicOutput, CommitRenamesAndCreatesTheDirectory)
{
    const fs::path dir = scratch("atomic_commit");
    const fs::path target = dir / "sub" / "frame.0001.exr";
    std::string tmp;
    {
        AtomicOutput out(target.string());
        tmp = out.temporaryPath();
        EXPECT_EQ(fs::path(tmp).parent_path(), target.parent_path());
        EXPECT_EQ(fs::path(tmp).extension(), ".exr");
        std::ofstream(tmp) << "complete";
        EXPECT_FALSE(fs::exists(target));
        out.commit();
    }
    EXPECT_TRUE(fs::exists(target));
    EXPECT_FALSE(fs::exists(tmp));
    std::ifstream in(target);
    std::string text;
    in >> text;
    EXPECT_EQ(text, "complete");
}

TEST(AtomicOutput, AbandonedOutputLeavesTheOldFileAndNoTemporary)
{
    const fs::path dir = scratch("atomic_abandon");
    const fs::path target = dir / "frame.exr";
    fs::create_directories(dir);
    std::ofstream(target) << "old";
    std::string tmp;
    {
        AtomicOutput out(target.string());
        tmp = out.temporaryPath();
        std::ofstream(tmp) << "partial";
    } // no commit: as if an exception was thrown mid-write
    EXPECT_FALSE(fs::exists(tmp));
    std::ifstream in(target);
    std::string text;
    in >> text;
    EXPECT_EQ(text, "old");
}

TEST(AtomicOutput, RemoveAllTemporariesUnlinksLiveFiles)
{
    const fs::path dir = scratch("atomic_signal");
    AtomicOutput out((dir / "a.vdb").string());
    std::ofstream(out.temporaryPath()) << "partial";
    ASSERT_TRUE(fs::exists(out.temporaryPath()));
    removeAllTemporaries();
    EXPECT_FALSE(fs::exists(out.temporaryPath()));
}

} // namespace
} // namespace hamilton
