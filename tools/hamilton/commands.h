#pragma once
/// \file commands.h
/// The subcommands of `hamilton`. Each lives in its own file (cmd_NAME.cpp),
/// parses its own arguments (argv[0] is the subcommand's name) and returns the
/// process exit code. Errors are thrown as hamilton::Error and reported by main.

namespace hamilton::cli {

int runRender(int argc, char** argv);
int runVolume(int argc, char** argv);
int runMesh(int argc, char** argv);
int runDiff(int argc, char** argv);
int runCheck(int argc, char** argv);
int runFarm(int argc, char** argv);
int runPreview(int argc, char** argv);

/// For subcommands not built yet: says so on stderr, returns the exit code 2.
int notYetBuilt(const char* name);

} // namespace hamilton::cli
