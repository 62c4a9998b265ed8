// output.grids (issue 29): the default, a subset in the file's order, the printed
// form and hash, and every refusal with its exact message and position.

#include "core/scene.h"
#include "scene_testing.h"
#include "core/scene_params.h"

#include <gtest/gtest.h>

using namespace hamilton;

namespace {

using hamilton::testing::errorOf;

unsigned bit(VdbGrid g) { return 1u << int(g); }

} // namespace

TEST(OutputGrids, DefaultIsEveryGrid)
{
    const Scene s = parseScene("", "scene.toml");
    EXPECT_EQ(s.base.output.grids, kAllVdbGrids);
    const std::string toml = toToml(s);
    EXPECT_NE(toml.find("grids = [\"surface\", \"density\", \"iterations\", \"orbit_trap\"]\n"), std::string::npos)
        << toml;
}

TEST(OutputGrids, SubsetInTheFilesOrderWhateverTheListsOrder)
{
    const Scene s = parseScene("[output]\ngrids = [\"density\", \"surface\"]\n", "scene.toml");
    EXPECT_EQ(s.base.output.grids, bit(VdbGrid::Surface) | bit(VdbGrid::Density));
    EXPECT_NE(toToml(s).find("grids = [\"surface\", \"density\"]\n"), std::string::npos);
    EXPECT_EQ(sceneHash(s), sceneHash(parseScene("[output]\ngrids = [\"surface\", \"density\"]\n", "scene.toml")));
    EXPECT_NE(sceneHash(s), sceneHash(parseScene("", "scene.toml")));
    const Scene o = parseScene("", "scene.toml", {"output.grids=[\"surface\"]"});
    EXPECT_EQ(o.base.output.grids, bit(VdbGrid::Surface));
    EXPECT_EQ(parseScene(toToml(o), "scene.toml").base.output.grids, o.base.output.grids);
}

TEST(OutputGrids, BadListsAreRefusedWithTheirPosition)
{
    EXPECT_EQ(errorOf("[output]\ngrids = [\"surface\", \"densty\"]\n"),
              "scene.toml:2:21: output.grids: unknown name \"densty\", expected one of \"surface\", \"density\", "
              "\"iterations\", \"orbit_trap\"; did you mean \"density\"?");
    EXPECT_EQ(errorOf("[output]\ngrids = [\"surface\", \"surface\"]\n"),
              "scene.toml:2:21: output.grids: \"surface\" is listed twice");
    EXPECT_EQ(errorOf("[output]\ngrids = []\n"),
              "scene.toml:2:9: output.grids: expected at least one of \"surface\", \"density\", \"iterations\", "
              "\"orbit_trap\", got []");
    // Every reader of the file needs the level set.
    EXPECT_EQ(errorOf("[output]\ngrids = [\"density\"]\n"),
              "scene.toml:2:9: output.grids: expected \"surface\" among the grids: every reader of the file needs "
              "the level set (--resume, Blender's Volume to Mesh); add it to the list");
}
