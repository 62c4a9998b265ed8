#pragma once
/// \file commands.h
/// The subcommands of `hamilton`. Each lives in its own file (cmd_NAME.cpp),
/// parses its own arguments (argv[0] is the subcommand's name) and returns the
/// process exit code. Errors are thrown as hamilton::Error and reported by main.
///
/// Two programs share this table (docs/DESIGN.md §1): `hamilton`, the front
/// (main.cpp), links only util and core, so that `--help`, `--version` and
/// `check` start in milliseconds; it hands every other command to
/// `hamilton-engine` beside it (engine.cpp) by exec, which links OpenVDB, Embree
/// and OpenEXR (whose relocations dominate a process's start-up, docs/DESIGN.md §1).

#include <iosfwd>

namespace hamilton::cli {

int runRender(int argc, char** argv);
int runVolume(int argc, char** argv);
int runMesh(int argc, char** argv);
int runDiff(int argc, char** argv);
int runCheck(int argc, char** argv);
int runFarm(int argc, char** argv);
int runPreview(int argc, char** argv);

/// One subcommand: its name, its usage line(s) and a one-line summary.
struct CommandInfo {
    const char* name;
    const char* usage;
    const char* summary;
    bool inFront;  ///< run by the front itself (it needs no OpenVDB, Embree, OpenEXR)
};

/// Every subcommand, in the order `hamilton --help` lists them.
const CommandInfo* commandTable(int& count);

/// The command with this name, or nullptr.
const CommandInfo* findCommand(const char* name);

/// `hamilton --help`.
void printHelp(std::ostream& os);

/// What `hamilton` does without a command: no arguments (help on stderr, 2),
/// --help, -h, help (help, 0), --version (0). Returns -1 when argv[1] is none of these.
int answerWithoutCommand(int argc, char** argv);

/// For an argv[1] that is no command and no option: the message with the nearest
/// name; returns the exit code 2.
int unknownCommand(const char* name);

/// The exit code for an error escaping a command: 2 for hamilton::Error (printed
/// as "hamilton: MESSAGE"), 70 for anything else ("internal error"). Call inside
/// a catch block.
int reportCurrentException();

} // namespace hamilton::cli
