#include "util/atomic_file.h"
#include "util/error.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace hamilton {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const char* name)
{
    fs::path dir = fs::path(HAMILTON_BINARY_DIR) / "tests" / "scratch" / name;
    fs::remove_all(dir);
    return dir;
}

std::string readAll(const fs::path& path)
{
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

TEST(AtomicOutput, CommitRenamesAndCreatesTheDirectory)
{
    const fs::path dir = scratch("atomic_commit");
    const fs::path target = dir / "sub" / "frame.0001.exr";
    std::string tmp;
    {
        AtomicOutput out(target.string(), OutputKind::Image);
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
    const std::string old = std::string("\x76\x2f\x31\x01", 4) + "old";  // an EXR's magic
    std::ofstream(target, std::ios::binary) << old;
    std::string tmp;
    {
        AtomicOutput out(target.string(), OutputKind::Image);
        tmp = out.temporaryPath();
        std::ofstream(tmp) << "partial";
    } // no commit: as if an exception was thrown mid-write
    EXPECT_FALSE(fs::exists(tmp));
    EXPECT_EQ(readAll(target), old);
}

TEST(AtomicOutput, RemoveAllTemporariesUnlinksLiveFiles)
{
    const fs::path dir = scratch("atomic_signal");
    AtomicOutput out((dir / "a.vdb").string(), OutputKind::Volume);
    std::ofstream(out.temporaryPath()) << "partial";
    ASSERT_TRUE(fs::exists(out.temporaryPath()));
    removeAllTemporaries();
    EXPECT_FALSE(fs::exists(out.temporaryPath()));
}

TEST(AtomicOutput, TemporariesAreNamedForTheirHostNamespaceAndProcess)
{
    // Two outputs of one target never share a temporary, and the name says whose
    // it is: the host, the boot, the PID namespace and the process (a second
    // namespace on the same machine has the same PIDs, so the PID alone collided).
    const fs::path dir = scratch("atomic_names");
    const std::string target = (dir / "f.0001.exr").string();
    AtomicOutput a(target, OutputKind::Image), b(target, OutputKind::Image);
    EXPECT_NE(a.temporaryPath(), b.temporaryPath());
    const std::string owner = temporaryOwner();
    const std::string expectedStart = (dir / (".f.0001.tmp-" + owner + "-")).string();
    EXPECT_EQ(a.temporaryPath().rfind(expectedStart, 0), 0u) << a.temporaryPath();
    EXPECT_EQ(a.temporaryPath().size(), expectedStart.size() + 16 + 4) << a.temporaryPath(); // 16 hex, ".exr"
    char host[256] = {};
    ASSERT_EQ(::gethostname(host, sizeof host - 1), 0);
    const std::string hostStart = std::string(host).substr(0, 4);
    EXPECT_EQ(owner.rfind(hostStart, 0), 0u) << owner;
    EXPECT_EQ(owner.substr(owner.rfind('-') + 1), std::to_string(::getpid()));
    char ns[64] = {};
    ASSERT_GT(::readlink("/proc/self/ns/pid", ns, sizeof ns - 1), 0);
    const std::string nsText(ns); // "pid:[INODE]"
    const std::string inode = nsText.substr(5, nsText.size() - 6);
    EXPECT_NE(owner.find("-" + inode + "-"), std::string::npos) << owner << " " << nsText;
}

TEST(AtomicOutput, CleanUpRemovesOnlyProvablyStaleTemporaries)
{
    const fs::path dir = scratch("atomic_stale");
    fs::create_directories(dir);
    const std::string target = (dir / "f.0001.exr").string();
    const pid_t dead = ::fork();
    if (dead == 0) ::_exit(0);
    int status = 0;
    ASSERT_EQ(::waitpid(dead, &status, 0), dead);
    const std::string hex = "-0123456789abcdef.exr";
    const std::string here = temporaryOwner(dead);         // this host and namespace, process gone
    const std::string prefix = here.substr(0, here.rfind('-'));
    const std::vector<std::string> kept = {
        ".f.0001.tmp-" + temporaryOwner(1) + hex,          // alive (init; or another user's: EPERM)
        ".f.0001.tmp-" + temporaryOwner() + hex,           // this process's own
        ".f.0001.tmp-otherhost-0123456789ab-4026531836-" + std::to_string(dead) + hex, // another host
        ".f.0001.tmp-" + prefix + "7-" + std::to_string(dead) + hex, // another PID namespace
        ".f.0001.tmp-" + std::to_string(dead) + "-0.exr",  // the old form: whose it is is unknown
        ".f.0001.tmp-" + here + "-0123.exr",               // not our form
        ".f.0002.tmp-" + here + hex,                       // another frame's
    };
    const std::string stale = ".f.0001.tmp-" + here + hex;
    for (const std::string& name : kept) std::ofstream(dir / name) << "x";
    std::ofstream(dir / stale) << "x";
    EXPECT_EQ(removeStaleTemporaries(target), 1);
    EXPECT_FALSE(fs::exists(dir / stale));
    for (const std::string& name : kept) EXPECT_TRUE(fs::exists(dir / name)) << name;
}

TEST(WriteTextFile, WritesTheTextWithTheModeLessTheUmask)
{
    const fs::path dir = scratch("text_file");
    const mode_t previous = ::umask(022);
    writeTextFile((dir / "report.json").string(), "{}\n", OutputKind::Json);
    writeTextFile((dir / "job.sh").string(), "#!/bin/bash\n", OutputKind::Script, 0755);
    writeTextFile((dir / "job.sh").string(), "#!/bin/bash\nexit 0\n", OutputKind::Script, 0777);  // replaces; umask applies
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
    EXPECT_THROW(writeTextFile((dir / "taken").string(), "text", OutputKind::Script), IoError);
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);  // only "taken"
}

} // namespace
} // namespace hamilton
