// output.layers and output.compression (issue 17): values, defaults, the printed
// form and hash, and every refusal with its exact message and position.

#include "core/scene.h"
#include "scene_testing.h"
#include "core/scene_params.h"

#include <gtest/gtest.h>

using namespace hamilton;

namespace {

using hamilton::testing::errorOf;

unsigned bit(ExrLayer l) { return 1u << int(l); }

} // namespace

TEST(OutputLayers, DefaultIsEveryLayerAndRle)
{
    const Scene s = parseScene("", "scene.toml");
    EXPECT_EQ(s.base.output.layers, kAllExrLayers);
    EXPECT_EQ(s.base.output.compression, "rle");
    const std::string toml = toToml(s);
    EXPECT_NE(toml.find("layers = [\"rgba\", \"z\", \"n\", \"p\", \"albedo\", \"iterations\", \"raw\"]\n"), std::string::npos)
        << toml;
    EXPECT_NE(toml.find("compression = \"rle\"\n"), std::string::npos) << toml;
}

TEST(OutputLayers, SubsetInTheFilesOrderWhateverTheListsOrder)
{
    const Scene s = parseScene("[output]\nlayers = [\"z\", \"rgba\"]\n", "scene.toml");
    EXPECT_EQ(s.base.output.layers, bit(ExrLayer::Rgba) | bit(ExrLayer::Z));
    EXPECT_NE(toToml(s).find("layers = [\"rgba\", \"z\"]\n"), std::string::npos);
    // The same set in another order is the same scene (same hash); another set is not.
    EXPECT_EQ(sceneHash(s), sceneHash(parseScene("[output]\nlayers = [\"rgba\", \"z\"]\n", "scene.toml")));
    EXPECT_NE(sceneHash(s), sceneHash(parseScene("", "scene.toml")));
    EXPECT_NE(sceneHash(s), sceneHash(parseScene("[output]\nlayers = [\"rgba\"]\n", "scene.toml")));
    // --set, as the benchmarks use it.
    const Scene o = parseScene("", "scene.toml", {"output.layers=[\"albedo\",\"n\"]"});
    EXPECT_EQ(o.base.output.layers, bit(ExrLayer::N) | bit(ExrLayer::Albedo));
    // The printed scene reads back to the same layers.
    EXPECT_EQ(parseScene(toToml(o), "scene.toml").base.output.layers, o.base.output.layers);
}

TEST(OutputLayers, CompressionChangesTheHash)
{
    const Scene a = parseScene("", "scene.toml");
    const Scene b = parseScene("[output]\ncompression = \"piz\"\n", "scene.toml");
    EXPECT_EQ(b.base.output.compression, "piz");
    EXPECT_NE(sceneHash(a), sceneHash(b));
    for (const char* c : {"none", "rle", "zips", "zip", "piz", "zip:9", "zips:4"})
        EXPECT_EQ(errorOf(std::string("[output]\ncompression = \"") + c + "\"\n"), "(no error)") << c;
    // Lossy ones with the half layers only.
    EXPECT_EQ(errorOf("[output]\nlayers = [\"rgba\", \"albedo\"]\ncompression = \"dwaa\"\n"), "(no error)");
    EXPECT_EQ(errorOf("[output]\nlayers = [\"rgba\"]\ncompression = \"b44\"\n"), "(no error)");
}

TEST(OutputLayers, BadNamesAreRefusedWithTheirPosition)
{
    EXPECT_EQ(errorOf("[output]\nlayers = [\"rgba\", \"albdo\"]\n"),
              "scene.toml:2:19: output.layers: unknown name \"albdo\", expected one of \"rgba\", \"z\", \"n\", \"p\", "
              "\"albedo\", \"iterations\", \"raw\"; did you mean \"albedo\"?");
    EXPECT_EQ(errorOf("[output]\nlayers = [\"z\", \"z\"]\n"), "scene.toml:2:16: output.layers: \"z\" is listed twice");
    EXPECT_EQ(errorOf("[output]\nlayers = []\n"),
              "scene.toml:2:10: output.layers: expected at least one of \"rgba\", \"z\", \"n\", \"p\", \"albedo\", "
              "\"iterations\", \"raw\", got []");
    EXPECT_EQ(errorOf("[output]\nlayers = \"rgba\"\n"),
              "scene.toml:2:10: output.layers: expected an array of names from \"rgba\", \"z\", \"n\", \"p\", "
              "\"albedo\", \"iterations\", \"raw\", got a string");
    EXPECT_EQ(errorOf("", {"output.layers=[\"rgb\"]"}).rfind("--set output.layers=[\"rgb\"]: output.layers: unknown "
                                                            "name \"rgb\"",
                                                            0),
              0u)
        << errorOf("", {"output.layers=[\"rgb\"]"});
}

TEST(OutputLayers, BadCompressionsAreRefusedWithTheirPosition)
{
    EXPECT_EQ(errorOf("[output]\ncompression = \"zipx\"\n"),
              "scene.toml:2:15: output.compression: expected one of OpenEXR's none, rle, zips, zip, piz, pxr24, b44, "
              "b44a, dwaa, dwab (zip and zips with an optional level, \"zips:1\"), got \"zipx\"; did you mean "
              "\"zips\"?");
    EXPECT_EQ(errorOf("[output]\ncompression = \"piz:3\"\n"),
              "scene.toml:2:15: output.compression: only zip and zips take a level, got \"piz:3\"");
    EXPECT_EQ(errorOf("[output]\ncompression = \"zip:0\"\n"),
              "scene.toml:2:15: output.compression: expected a zlib level 1 to 9 after \"zip:\", got \"zip:0\"");
    EXPECT_EQ(errorOf("[output]\ncompression = \"pxr24\"\n"),
              "scene.toml:2:15: output.compression: \"pxr24\" is lossy; the float layers (z, n, p, iterations) need a "
              "lossless one (none, rle, zips, zip, piz), or set output.layers to [\"rgba\"] or [\"rgba\", "
              "\"albedo\"]");
}
