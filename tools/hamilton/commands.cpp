#include "commands.h"

#include "hamilton/version.h"
#include "util/error.h"
#include "util/printable.h"
#include "util/spelling.h"

#include <cstring>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

namespace hamilton::cli {

namespace {

const CommandInfo kCommands[] = {
    {"render",
     "SCENE [--frames 1-120x2] [--output PATTERN] [--set key=value]... [--resume] [--threads N] "
     "[--vdb PATTERN] [--direct]",
     "render frames of a scene (EXR with every layer, or PNG, JPEG, TIFF, ...)", false},
    {"volume", "SCENE [--frame N] --output FILE.vdb [--set key=value]...",
     "build one frame's volume and write it as OpenVDB", false},
    {"mesh",
     "SCENE [--frame N | --frames LIST] --output PATTERN.{ply,obj,stl} [--adaptivity A]\n"
     "          [--scale S | --size-mm L] [--normals] [--set key=value]... [--resume]",
     "mesh the level set of frames as PLY, OBJ or STL", false},
    {"diff",
     "A B [--fail X] [--failpercent P] [--hardfail X] [--warn X] [--warnpercent P]\n"
     "          [--channels R,G,B,A] [--diff-image OUT] [--report DIR] [--json FILE]",
     "compare two images or sequences", false},
    {"check", "SCENE [--set key=value]...", "validate a scene and print the effective scene", true},
    {"farm",
     "slurm SCENE --frames 1-1000 --chunk 10 --output PATTERN [--submit]\n"
     "          hamilton farm status SCENE --frames 1-1000 --output PATTERN",
     "render frame ranges on a Slurm cluster by job arrays", false},
    {"preview",
     "PATTERN [--sheet FILE.png] [--movie FILE.mp4] [--columns N] [--width W] [--fps N | --scene SCENE]",
     "a contact sheet or an H.264 movie of a sequence", false},
};

} // namespace

const CommandInfo* commandTable(int& count)
{
    count = int(sizeof kCommands / sizeof kCommands[0]);
    return kCommands;
}

const CommandInfo* findCommand(const char* name)
{
    for (const CommandInfo& c : kCommands)
        if (std::strcmp(c.name, name) == 0) return &c;
    return nullptr;
}

void printHelp(std::ostream& os)
{
    os << "hamilton " << kVersion
       << " - offscreen renderer for quaternion Julia fractals\n\n"
          "usage: hamilton COMMAND [ARGS...]\n"
          "       hamilton COMMAND --help\n\n"
          "commands:\n";
    for (const CommandInfo& c : kCommands) {
        os << "  " << c.name << std::string(8 - std::strlen(c.name), ' ') << c.summary << "\n"
           << "          hamilton " << c.name << " " << c.usage << "\n";
    }
    os << "\noptions:\n  --help       this text\n  --version    print the version\n";
}

int answerWithoutCommand(int argc, char** argv)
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
        std::cout << "hamilton " << kVersion << "\n";
        return 0;
    }
    return -1;
}

int unknownCommand(const char* name)
{
    std::vector<std::string> names = {"--help", "--version"};
    for (const CommandInfo& c : kCommands) names.push_back(c.name);
    const std::string hint = nearestName(name, names);
    std::cerr << "hamilton: unknown command " << quotedName(name)
              << (hint.empty() ? "" : "; did you mean '" + hint + "'?") << " (see 'hamilton --help')\n";
    return 2;
}

int reportCurrentException()
{
    try {
        throw;
    } catch (const Error& e) {
        std::cerr << "hamilton: " << printableLines(e.what()) << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "hamilton: internal error: " << printableLines(e.what()) << "\n";
        return 70;
    }
}

} // namespace hamilton::cli
