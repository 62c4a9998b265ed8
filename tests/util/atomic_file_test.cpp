#include "util/atomic_file.h"
#include "util/error.h"

#include "scratch_files.h"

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
using testing::readAll;
using testing::scratchPath;

TEST(AtomicOutput, CommitRenamesAndCreatesTheDirectory)
{
    const fs::path dir = scratchPath("atomic_commit");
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
    const fs::path dir = scratchPath("atomic_abandon");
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
    const fs::path dir = scratchPath("atomic_signal");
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
    const fs::path dir = scratchPath("atomic_names");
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
    const fs::path dir = scratchPath("atomic_stale");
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

TEST(AtomicOutput, AValidNameOfManyBytesGetsATemporaryWithinNameMax)
{
    // A 244-byte name is valid (NAME_MAX is 255), but ".NAME.tmp-OWNER-RANDOM.exr"
    // passed 255 and every write failed with "File name too long".
    const fs::path dir = scratchPath("atomic_long");
    const std::string stem(240, 'n');
    const fs::path target = dir / (stem + ".exr");
    {
        AtomicOutput out(target.string(), OutputKind::Image);
        const std::string name = fs::path(out.temporaryPath()).filename().string();
        EXPECT_LE(name.size(), kMaxFileName) << name;
        EXPECT_EQ(name.rfind("." + temporaryStem(target.string()) + ".tmp-" + temporaryOwner() + "-", 0), 0u) << name;
        out.writeBytes("complete", 8);
        out.commit();
    }
    EXPECT_EQ(readAll(target), "complete");
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);  // no temporary
}

TEST(TemporaryStem, IsTheStemUnlessATemporaryCouldPassNameMax)
{
    EXPECT_EQ(temporaryStem("out/f.0001.exr"), "f.0001");
    const std::string fits(255 - (1 + 5 + 48 + 1 + 16 + 8), 'a');  // the longest stem kept
    EXPECT_EQ(temporaryStem("out/" + fits + ".exr"), fits);
    // Longer: cut, with a hash of the whole stem, the same for every writer, and
    // different for two names that differ only past the cut.
    const std::string a = std::string(230, 'a') + "1", b = std::string(230, 'a') + "2";
    const std::string stemA = temporaryStem("out/" + a + ".exr");
    EXPECT_EQ(stemA.size(), fits.size());
    EXPECT_EQ(stemA.substr(0, fits.size() - 9), fits.substr(0, fits.size() - 9));
    EXPECT_EQ(stemA[fits.size() - 9], '~');
    EXPECT_EQ(stemA, temporaryStem("elsewhere/" + a + ".exr"));
    EXPECT_NE(stemA, temporaryStem("out/" + b + ".exr"));
    // Never half a UTF-8 character: 'é' is two bytes, so 100 of them cannot be cut
    // at an odd byte.
    std::string accents;
    for (int i = 0; i < 100; ++i) accents += "\xc3\xa9";
    const std::string stemE = temporaryStem(accents + ".exr");
    const std::string kept = stemE.substr(0, stemE.find('~'));
    EXPECT_EQ(kept.size() % 2, 0u);
    EXPECT_EQ(kept, accents.substr(0, kept.size()));
}

TEST(AtomicOutput, CleanUpFindsTheStaleTemporaryOfALongName)
{
    const fs::path dir = scratchPath("atomic_stale_long");
    fs::create_directories(dir);
    const std::string target = (dir / (std::string(240, 'n') + ".exr")).string();
    const pid_t dead = ::fork();
    if (dead == 0) ::_exit(0);
    int status = 0;
    ASSERT_EQ(::waitpid(dead, &status, 0), dead);
    const fs::path stale = dir / ("." + temporaryStem(target) + ".tmp-" + temporaryOwner(dead) + "-0123456789abcdef.exr");
    std::ofstream(stale) << "x";
    ASSERT_TRUE(fs::exists(stale));
    EXPECT_EQ(removeStaleTemporaries(target), 1);
    EXPECT_FALSE(fs::exists(stale));
}

TEST(AtomicOutput, AFailureNamesTheFileAskedForNotTheTemporary)
{
    const fs::path dir = scratchPath("atomic_fail_name");
    const std::string target = (dir / "movie.mp4").string();
    AtomicOutput out(target, OutputKind::Movie);
    try {
        out.fail(out.temporaryPath() + ": Invalid argument");
        FAIL() << "no IoError";
    } catch (const IoError& e) {
        EXPECT_EQ(std::string(e.what()), "cannot write '" + target + "': " + target + ": Invalid argument");
    }
}

TEST(AtomicOutput, MessagesShowControlCharactersInTheNameEscaped)
{
    const fs::path dir = scratchPath("atomic_control");
    fs::create_directories(dir / "a\nb.exr");  // a directory: cannot be an output
    try {
        checkOutputPath((dir / "a\nb.exr").string());
        FAIL() << "no IoError";
    } catch (const IoError& e) {
        const std::string shown = dir.string() + "/a\\x0ab.exr";
        EXPECT_EQ(std::string(e.what()), "cannot write '" + shown + "': it is a directory (expected a file name, such as '" +
                                             shown + "/frame.####.exr')");
    }
}

TEST(WriteTextFile, WritesTheTextWithTheModeLessTheUmask)
{
    const fs::path dir = scratchPath("text_file");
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
    const fs::path dir = scratchPath("text_file_fail");
    fs::create_directories(dir / "taken" / "child");  // a non-empty directory cannot be replaced
    EXPECT_THROW(writeTextFile((dir / "taken").string(), "text", OutputKind::Script), IoError);
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);  // only "taken"
}

} // namespace
} // namespace hamilton
