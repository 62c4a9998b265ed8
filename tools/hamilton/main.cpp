// hamilton: one command, several subcommands (as oiiotool or git). No algorithms
// live here: each subcommand parses its arguments and calls the libraries.

#include "commands.h"

#include "util/error.h"
#include "util/spelling.h"
#include "hamilton/version.h"

#include <cstring>
#include <iostream>
#include <string>
#include <vector>

namespace {

struct Command {
    const char* name;
    int (*run)(int, char**);
    const char* usage;
    const char* summary;
};

const Command kCommands[] = {
    {"render", hamilton::cli::runRender,
     "SCENE [--frames 1-120x2] [--output PATTERN] [--set key=value]... [--resume] [--threads N] "
     "[--vdb PATTERN] [--direct]",
     "render frames of a scene (EXR with every layer, or PNG, JPEG, TIFF, ...)"},
    {"volume", hamilton::cli::runVolume, "SCENE [--frame N] --output FILE.vdb [--set key=value]...",
     "build one frame's volume and write it as OpenVDB"},
    {"mesh", hamilton::cli::runMesh,
     "SCENE [--frame N | --frames LIST] --output PATTERN.{ply,obj,stl} [--adaptivity A]\n"
     "          [--scale S | --size-mm L] [--normals] [--set key=value]... [--resume]",
     "mesh the level set of frames as PLY, OBJ or STL"},
    {"diff", hamilton::cli::runDiff, "A B [--fail X] [--failpercent P] [--hardfail X] [--warn X] [--warnpercent P]\n"
     "          [--channels R,G,B,A] [--diff-image OUT] [--report DIR] [--json FILE]",
     "compare two images or sequences"},
    {"check", hamilton::cli::runCheck, "SCENE [--set key=value]...",
     "validate a scene and print the effective scene"},
    {"farm", hamilton::cli::runFarm,
     "slurm SCENE --frames 1-1000 --chunk 10 --output PATTERN [--submit]\n"
     "          hamilton farm status SCENE --frames 1-1000 --output PATTERN",
     "render frame ranges on a Slurm cluster by job arrays"},
    {"preview", hamilton::cli::runPreview,
     "PATTERN [--sheet FILE.png] [--movie FILE.mp4] [--columns N] [--width W] [--fps N | --scene SCENE]",
     "a contact sheet or an H.264 movie of a sequence"},
};

void printHelp(std::ostream& os)
{
    os << "hamilton " << hamilton::kVersion
       << " - offscreen renderer for quaternion Julia fractals\n\n"
          "usage: hamilton COMMAND [ARGS...]\n"
          "       hamilton COMMAND --help\n\n"
          "commands:\n";
    for (const Command& c : kCommands) {
        os << "  " << c.name << std::string(8 - std::strlen(c.name), ' ') << c.summary << "\n"
           << "          hamilton " << c.name << " " << c.usage << "\n";
    }
    os << "\noptions:\n  --help       this text\n  --version    print the version\n";
}

} // namespace

namespace hamilton::cli {

int notYetBuilt(const char* name)
{
    std::cerr << "hamilton: '" << name << "' is not built yet in this version\n";
    return 2;
}

} // namespace hamilton::cli

int main(int argc, char** argv)
{
    if (argc < 2) {
        printHelp(std::cerr);
        return 2;
    }
    const std::string first = argv[1];
    if (first == "--help" || first == "-h" || first == "help") {
        printHelp(std::cout);
        return 0;
    }
    if (first == "--version") {
        std::cout << "hamilton " << hamilton::kVersion << "\n";
        return 0;
    }
    for (const Command& c : kCommands) {
        if (first != c.name) continue;
        try {
            return c.run(argc - 1, argv + 1);
        } catch (const hamilton::Error& e) {
            std::cerr << "hamilton: " << e.what() << "\n";
            return 2;
        } catch (const std::exception& e) {
            std::cerr << "hamilton: internal error: " << e.what() << "\n";
            return 70;
        }
    }
    std::vector<std::string> names = {"--help", "--version"};
    for (const Command& c : kCommands) names.push_back(c.name);
    const std::string hint = hamilton::nearestName(first, names);
    std::cerr << "hamilton: unknown command '" << first << "'" << (hint.empty() ? "" : "; did you mean '" + hint + "'?")
              << " (see 'hamilton --help')\n";
    return 2;
}
