// hamilton check SCENE [--set key=value]...: validate a scene and print the
// effective scene as TOML on stdout (it loads back to the same scene).
// Hidden: `hamilton check --param-table` prints the parameter table of scenes/README.md.

#include "commands.h"

#include "core/scene.h"

#include "arguments.h"

#include <iostream>

namespace hamilton::cli {

int runCheck(int argc, char** argv)
{
    std::string scenePath;
    std::vector<std::string> overrides;
    bool paramTable = false;
    CLI::App app("Validate a scene and print the effective scene as TOML (stdout); it loads back to the same "
                 "scene.",
                 "hamilton check");
    app.add_option("SCENE", scenePath, "the scene file (TOML)");
    app.add_option("--set", overrides, "override a scene parameter, key=value (repeatable)")
        ->allow_extra_args(false);
    app.add_flag("--param-table", paramTable, "print the Markdown parameter table of scenes/README.md")
        ->group(""); // hidden
    if (auto code = parseArguments(app, argc, argv, "check", 2, [&] {
            if (!paramTable && scenePath.empty()) throw CLI::RequiredError("SCENE");
        }))
        return *code;
    if (paramTable) {
        std::cout << parameterTableMarkdown();
        return 0;
    }
    const Scene scene = loadScene(scenePath, overrides);
    std::cout << toToml(scene);
    return 0;
}

} // namespace hamilton::cli
