// Names as messages print them (util/printable.h).

#include "util/printable.h"

#include <gtest/gtest.h>

namespace hamilton {
namespace {

TEST(Printable, ControlCharactersBecomeHexEscapes)
{
    EXPECT_EQ(printable("out/f.0001.exr"), "out/f.0001.exr");
    // A newline, an ANSI colour sequence, a carriage return, DEL and a NUL.
    EXPECT_EQ(printable(std::string("dir\ntouch pwned\x1b[31m\r\x7f", 22) + std::string(1, '\0')),
              "dir\\x0atouch pwned\\x1b[31m\\x0d\\x7f\\x00");
    // Bytes above 0x7f (UTF-8) are text, not control characters.
    EXPECT_EQ(printable("caf\xc3\xa9"), "caf\xc3\xa9");
}

TEST(Printable, QuotedNameIsThePrintableNameInSingleQuotes)
{
    EXPECT_EQ(quotedName("a\tb.png"), "'a\\x09b.png'");
}

TEST(Printable, PrintableLinesKeepsTheLinesOfAMessage)
{
    EXPECT_EQ(printableLines("first\nsecond\x1b[2J\n"), "first\nsecond\\x1b[2J\n");
    EXPECT_EQ(printableLines(""), "");
}

} // namespace
} // namespace hamilton
