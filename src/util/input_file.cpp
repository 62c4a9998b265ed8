#include "util/input_file.h"

#include "util/error.h"
#include "util/printable.h"

#include <sys/stat.h>

namespace hamilton {

namespace {

/// What `st` describes when it is not a regular file ("is a FIFO (named pipe), not a
/// regular file"), or nothing.
std::optional<std::string> notRegular(const struct stat& st)
{
    if (S_ISREG(st.st_mode)) return std::nullopt;
    const char* what = "an entry of an unknown kind";
    if (S_ISFIFO(st.st_mode)) what = "a FIFO (named pipe)";
    else if (S_ISDIR(st.st_mode)) what = "a directory";
    else if (S_ISCHR(st.st_mode)) what = "a character device";
    else if (S_ISBLK(st.st_mode)) what = "a block device";
    else if (S_ISSOCK(st.st_mode)) what = "a socket";
    return std::string("is ") + what + ", not a regular file";
}

} // namespace

std::optional<std::string> notRegularFile(const std::string& path)
{
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) return std::nullopt;
    return notRegular(st);
}

void requireRegularFile(const std::string& path)
{
    // One stat(2) answers both: whether it is there, and what it is.
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) throw IoError("cannot read " + quotedName(path) + ": no such file");
    if (const std::optional<std::string> what = notRegular(st)) throw IoError("cannot read " + quotedName(path) + ": " + *what);
}

} // namespace hamilton
