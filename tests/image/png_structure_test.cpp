// A PNG's chunks checked before a codec reads it (image/png_structure.h).

#include "image/png_structure.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace hamilton::image {
namespace {

const std::string kSignature("\x89PNG\r\n\x1a\n", 8);

/// A chunk: big-endian length, type, data, and four CRC bytes (not checked here).
std::string chunk(const std::string& type, const std::string& data)
{
    const auto n = std::uint32_t(data.size());
    const char length[4] = {char(n >> 24), char(n >> 16), char(n >> 8), char(n)};
    return std::string(length, 4) + type + data + std::string(4, '\0');
}

/// `bytes` written to a scratch file; its path.
std::string file(const std::string& name, const std::string& bytes)
{
    const std::filesystem::path dir = std::filesystem::path(HAMILTON_BINARY_DIR) / "tests" / "scratch" / "png_structure";
    std::filesystem::create_directories(dir);
    const std::string path = (dir / name).string();
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
}

const std::string kIhdr = chunk("IHDR", std::string(13, '\1'));
const std::string kIdat = chunk("IDAT", std::string(100, '\2'));
const std::string kIend = chunk("IEND", "");

TEST(PngStructure, AWholePngAndAFileThatIsNoPngHaveNoProblem)
{
    EXPECT_EQ(pngStructureProblem(file("whole.png", kSignature + kIhdr + kIdat + kIdat + kIend)), "");
    EXPECT_EQ(pngStructureProblem(file("text.png", "not a png at all")), "");
}

TEST(PngStructure, AChunkPastTheEndOfTheFileIsCutShort)
{
    // IDAT at byte 8 + 25 = 33 declares 100 bytes; the file stops 50 bytes into them.
    const std::string bytes = kSignature + kIhdr + kIdat.substr(0, 58);
    EXPECT_EQ(pngStructureProblem(file("cut.png", bytes)),
              "it is not a whole PNG: chunk IDAT at byte 33 declares 100 bytes, but the file ends at byte " +
                  std::to_string(bytes.size()) + " (cut short?)");
}

TEST(PngStructure, WholeChunksWithoutIendAreCutShort)
{
    const std::string bytes = kSignature + kIhdr + kIdat;
    EXPECT_EQ(pngStructureProblem(file("no_iend.png", bytes)),
              "it is not a whole PNG: the file ends at byte " + std::to_string(bytes.size()) +
                  " with no IEND chunk (cut short?)");
    EXPECT_EQ(pngStructureProblem(file("signature.png", kSignature)),
              "it is not a whole PNG: the file ends at byte 8, before its IHDR chunk");
}

TEST(PngStructure, IhdrComesFirstAndIdatBeforeIend)
{
    EXPECT_EQ(pngStructureProblem(file("idat_first.png", kSignature + kIdat + kIhdr + kIend)),
              "it is not a whole PNG: its first chunk is IDAT of 100 bytes (expected IHDR of 13)");
    EXPECT_EQ(pngStructureProblem(file("no_idat.png", kSignature + kIhdr + kIend)),
              "it is not a whole PNG: chunk IEND at byte 33 comes before any IDAT chunk (no pixels)");
}

TEST(PngStructure, ALengthAboveTwoToTheThirtyOneIsRefused)
{
    const std::string huge = std::string("\x80\0\0\0", 4) + "IDAT";
    EXPECT_EQ(pngStructureProblem(file("huge_length.png", kSignature + kIhdr + huge)),
              "it is not a whole PNG: chunk IDAT at byte 33 declares 2147483648 bytes (at most 2147483647 are "
              "allowed)");
}

} // namespace
} // namespace hamilton::image
