#include "util/input_file.h"

#include "util/error.h"

#include <sys/stat.h>

namespace hamilton {

std::optional<std::string> notRegularFile(const std::string& path)
{
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) return std::nullopt;
    const char* what = nullptr;
    if (S_ISREG(st.st_mode)) return std::nullopt;
    if (S_ISFIFO(st.st_mode)) what = "a FIFO (named pipe)";
    else if (S_ISDIR(st.st_mode)) what = "a directory";
    else if (S_ISCHR(st.st_mode)) what = "a character device";
    else if (S_ISBLK(st.st_mode)) what = "a block device";
    else if (S_ISSOCK(st.st_mode)) what = "a socket";
    else what = "an entry of an unknown kind";
    return std::string("is ") + what + ", not a regular file";
}

void requireRegularFile(const std::string& path)
{
    if (const std::optional<std::string> what = notRegularFile(path))
        throw IoError("cannot read '" + path + "': " + *what);
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) throw IoError("cannot read '" + path + "': no such file");
}

} // namespace hamilton
