// util/input_file.h: what an input is, asked without opening it (issue 28: a FIFO
// opened for reading blocks until a writer comes).
#include "util/error.h"
#include "util/input_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sys/stat.h>
#include <unistd.h>

using namespace hamilton;

namespace {

std::string scratch(const std::string& name)
{
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("hamilton-input-file-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    return (dir / name).string();
}

std::string messageOf(const std::string& path)
{
    try {
        requireRegularFile(path);
    } catch (const IoError& e) {
        return e.what();
    }
    return "";
}

} // namespace

TEST(InputFile, AFifoIsNamedWithoutBlocking)
{
    const std::string fifo = scratch("pipe.exr");
    std::filesystem::remove(fifo);
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    EXPECT_EQ(notRegularFile(fifo).value_or(""), "is a FIFO (named pipe), not a regular file");
    EXPECT_EQ(messageOf(fifo), "cannot read '" + fifo + "': is a FIFO (named pipe), not a regular file");
    std::filesystem::remove(fifo);
}

TEST(InputFile, OtherKindsAreNamed)
{
    const std::string dir = scratch("adir");
    std::filesystem::create_directories(dir);
    EXPECT_EQ(notRegularFile(dir).value_or(""), "is a directory, not a regular file");
    EXPECT_EQ(notRegularFile("/dev/null").value_or(""), "is a character device, not a regular file");
    EXPECT_EQ(messageOf(dir + "/none.exr"), "cannot read '" + dir + "/none.exr': no such file");
    std::filesystem::remove_all(std::filesystem::path(dir).parent_path());
}

TEST(InputFile, ARegularFileAndALinkToOnePass)
{
    const std::string file = scratch("f.exr"), link = scratch("l.exr");
    std::ofstream(file) << "x";
    std::filesystem::remove(link);
    std::filesystem::create_symlink(file, link);
    EXPECT_FALSE(notRegularFile(file));
    EXPECT_FALSE(notRegularFile(link));
    EXPECT_EQ(messageOf(link), "");
    std::filesystem::remove_all(std::filesystem::path(file).parent_path());
}
