#pragma once
/// \file printable.h
/// Names as messages print them. A file name may hold any byte but '/' and NUL: a
/// newline, an escape sequence or a carriage return printed raw would move a
/// terminal's cursor, forge a line of the log or start a command in a script. So
/// every message that names a file, a pattern or a folder shows it through these,
/// with each control character as \xNN (as the farm's refusals show a newline:
/// `\x0a`).

#include <string>
#include <string_view>

namespace hamilton {

/// `text` with every control character (a byte below 0x20, and 0x7f) written as
/// the four characters \xNN (two lowercase hex digits); every other byte as it is.
std::string printable(std::string_view text);

/// printable(text) line by line: the newlines between lines are kept. What the
/// command line prints of an error, so that a name that reached a message
/// unescaped still cannot send the terminal a control sequence.
std::string printableLines(std::string_view text);

/// `path` as messages name a file: printable(path) in single quotes ('out/f.exr').
std::string quotedName(std::string_view path);

} // namespace hamilton
