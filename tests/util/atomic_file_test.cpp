#include "util/atomic_file.h"
#include "util/error.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include <sys/stat.h>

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

std::string readAll(const fs::path& path)
{
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

TEST(WriteTextFile, WritesTheTextWithTheModeLessTheUmask)
{
    const fs::path dir = scratch("text_file");
    const mode_t previous = ::umask(022);
    writeTextFile((dir / "report.json").string(), "{}\n");
    writeTextFile((dir / "job.sh").string(), "#!/bin/bash\n", 0755);
    writeTextFile((dir / "job.sh").string(), "#!/bin/bash\nexit 0\n", 0777);  // replaces; umask applies
    ::umask(previous);
    EXPECT_EQ(readAll(dir / "report.json"), "{}\n");
    EXPECT_EQ(readAll(dir / "job.sh"), "#!/bin/bash\nexit 0\n");
    using fs::perms;
    EXPECT_EQ(fs::status(dir / "report.json").permissions(),
              perms::owner_read | perms::owner_write | perms::group_read | perms::others_read);
    EXPECT_EQ(fs::status(dir / "job.sh").permissions(),
              perms::owner_all | perms::group_read | perms::group_exec | perms::others_read | perms::others_exec);
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 2);  // no temporaries
}

TEST(WriteTextFile, AFailedRenameLeavesNoTemporary)
{
    const fs::path dir = scratch("text_file_fail");
    fs::create_directories(dir / "taken" / "child");  // a non-empty directory cannot be replaced
    EXPECT_THROW(writeTextFile((dir / "taken").string(), "text"), IoError);
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);  // only "taken"
}

} // namespace
} // namespace hamilton
