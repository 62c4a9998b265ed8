// What an output may replace (util/output_kind.h, issue 28): the kind's
// extension, and an existing file only when empty or of the kind by its magic.
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/output_kind.h"

#include "scratch_files.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace hamilton {
namespace {

namespace fs = std::filesystem;
using testing::emptyScratch;
using testing::readAll;

void put(const fs::path& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

std::string refusal(const std::string& path, OutputKind kind)
{
    try {
        checkOutputTarget(path, kind);
    } catch (const IoError& e) {
        return e.what();
    }
    return "";
}

std::string found(const std::string& bytes)
{
    return identifyContents(bytes.substr(0, 4096), bytes.size() >= 18 ? bytes.substr(bytes.size() - 18) : "",
                            bytes.size());
}

TEST(OutputKind, TheNameMustEndInTheKindsExtension)
{
    const fs::path dir = emptyScratch("kind_extension");
    const std::string txt = (dir / "important.txt").string();
    EXPECT_EQ(refusal(txt, OutputKind::Volume),
              "cannot write '" + txt + "': an OpenVDB volume is written here, so the name must end in .vdb; got '.txt'");
    EXPECT_EQ(refusal(txt, OutputKind::Mesh),
              "cannot write '" + txt + "': a mesh is written here, so the name must end in .ply, .obj, .stl; got '.txt'");
    EXPECT_EQ(refusal("f.0001", OutputKind::Image),
              "cannot write 'f.0001': no extension to choose the format by; write one of .exr (every layer), .png, "
              ".jpg, .tif, .hdr, .tga, .webp, .bmp");
    EXPECT_EQ(refusal("f.gif", OutputKind::Image),
              "cannot write 'f.gif': '.gif' is not an image format Hamilton writes; write one of .exr (every layer), "
              ".png, .jpg, .tif, .hdr, .tga, .webp, .bmp");
    EXPECT_EQ(refusal("m.txt", OutputKind::Movie),
              "cannot write 'm.txt': a movie is written here, so the name must end in .mp4, .mov, .mkv; got '.txt'");
    EXPECT_EQ(refusal((dir / "V.VDB").string(), OutputKind::Volume), "");  // case-insensitive
    EXPECT_EQ(refusal((dir / "f.JPEG").string(), OutputKind::Image), "");
    EXPECT_EQ(refusal((dir / "job").string(), OutputKind::Script), "");  // scripts: any name
}

TEST(OutputKind, AFileOfAnotherKindIsNeverReplaced)
{
    const fs::path dir = emptyScratch("kind_foreign");
    const fs::path passwd = dir / "passwd.vdb";
    put(passwd, "root:x:0:0:root:/root:/bin/bash\n");
    EXPECT_EQ(refusal(passwd.string(), OutputKind::Volume),
              "cannot write '" + passwd.string() +
                  "': it exists and holds text, not an OpenVDB volume; Hamilton replaces only an empty file or an "
                  "OpenVDB volume (remove the file or choose another name)");
    // Through AtomicOutput too: refused before a temporary exists, the file kept.
    EXPECT_THROW(AtomicOutput(passwd.string(), OutputKind::Volume), IoError);
    EXPECT_EQ(readAll(passwd), "root:x:0:0:root:/root:/bin/bash\n");
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);

    const fs::path png = dir / "frame.png";
    put(png, std::string("\x20\x42\x44\x56", 4) + std::string(60, '\0'));  // a VDB under a .png name
    EXPECT_NE(refusal(png.string(), OutputKind::Image).find("it exists and holds an OpenVDB volume, not an image"),
              std::string::npos);
    const fs::path ply = dir / "m.ply";
    put(ply, std::string("\x89PNG\r\n\x1a\n", 8) + "rest");
    EXPECT_NE(refusal(ply.string(), OutputKind::Mesh).find("holds a PNG image, not a mesh"), std::string::npos);
    const fs::path html = dir / "index.html";
    put(html, "{\"a\": 1}\n");
    EXPECT_NE(refusal(html.string(), OutputKind::Html).find("holds JSON, not an HTML page"), std::string::npos);
}

TEST(OutputKind, AnEmptyFileOrOneOfTheKindIsReplaced)
{
    const fs::path dir = emptyScratch("kind_same");
    put(dir / "empty.vdb", "");
    EXPECT_EQ(refusal((dir / "empty.vdb").string(), OutputKind::Volume), "");
    const std::pair<const char*, std::string> ours[] = {
        {"v.vdb", std::string("\x20\x42\x44\x56\0\0\0\0", 8)},
        {"f.exr", std::string("\x76\x2f\x31\x01", 4)},
        {"f.png", std::string("\x89PNG\r\n\x1a\n", 8)},
        {"f.jpg", std::string("\xff\xd8\xff\xe0", 4)},
        {"f.tif", std::string("II*\0", 4)},
        {"f.tiff", std::string("MM\0*", 4)},
        {"f.hdr", "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n"},
        {"f.webp", std::string("RIFF\x40\0\0\0WEBPVP8 ", 16)},
        {"f.ppm", "P6\n8 8\n255\n"},
        {"m.ply", "ply\nformat binary_little_endian 1.0\n"},
        {"m.obj", "# tag\n# 3 vertices\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"},
        {"m.stl", std::string(80, ' ') + std::string("\1\0\0\0", 4) + std::string(50, '\0')},
        {"a.mp4", std::string("\0\0\0\x20" "ftypisom", 12)},
        {"r.json", "{\n  \"frames\": []\n}\n"},
        {"index.html", "<!DOCTYPE html>\n<html lang=\"en\">\n"},
    };
    const OutputKind kinds[] = {OutputKind::Volume, OutputKind::Image, OutputKind::Image, OutputKind::Image,
                                OutputKind::Image,  OutputKind::Image, OutputKind::Image, OutputKind::Image,
                                OutputKind::Image,  OutputKind::Mesh,  OutputKind::Mesh,  OutputKind::Mesh,
                                OutputKind::Movie,  OutputKind::Json,  OutputKind::Html};
    for (std::size_t i = 0; i < std::size(ours); ++i) {
        put(dir / ours[i].first, ours[i].second);
        EXPECT_EQ(refusal((dir / ours[i].first).string(), kinds[i]), "") << ours[i].first;
    }
    // A TGA has no magic: a TGA 2.0 footer, or a plausible TGA 1.0 header.
    std::string tga(18, '\0');
    tga[2] = 2, tga[12] = 8, tga[14] = 8, tga[16] = 32;
    EXPECT_EQ(found(tga + std::string(256, '\x7f')), "a TGA image");
    EXPECT_EQ(found(std::string(40, '\x01') + std::string(8, '\0') + "TRUEVISION-XFILE." + std::string(1, '\0')),
              "a TGA image");
    EXPECT_EQ(found("#!/bin/bash\n"), "a script");
    EXPECT_EQ(found("scene: a.toml\n"), "a farm summary");
    EXPECT_EQ(found("[volume]\nvoxel_size = 0.1\n"), "text");  // a TOML scene is not JSON
    EXPECT_EQ(found(std::string("\x01\x02\x03", 3) + std::string(100, '\0')), "binary data of no kind Hamilton writes");
}

TEST(OutputKind, CommitRefusesAFileOfAnotherKindThatAppearedMeanwhile)
{
    const fs::path dir = emptyScratch("kind_commit");
    const fs::path target = dir / "v.vdb";
    std::string temporary;
    {
        AtomicOutput out(target.string(), OutputKind::Volume);
        temporary = out.temporaryPath();
        const std::string vdb = std::string("\x20\x42\x44\x56", 4) + "volume";
        out.writeBytes(vdb.data(), vdb.size());
        put(target, "someone else's notes\n");  // written while the volume was
        EXPECT_THROW(out.commit(), IoError);
    }
    EXPECT_EQ(readAll(target), "someone else's notes\n");
    EXPECT_FALSE(fs::exists(temporary));
}

} // namespace
} // namespace hamilton
