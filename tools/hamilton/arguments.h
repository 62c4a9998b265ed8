#pragma once
/// \file arguments.h
/// Argument parsing shared by the subcommands (CLI11), and the checks of their
/// arguments that read no scene yet.

#include <CLI/CLI.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace hamilton {
struct Scene;
}

namespace hamilton::cli {

/// Parses argv into `app`, then runs `validate` (which may throw CLI::ParseError).
/// Returns the exit code to return at once — 0 after printing --help to stdout,
/// `errorCode` after a usage error, reported on stderr as
/// "hamilton: NAME: message (see 'hamilton NAME --help')" — or nothing when the
/// command should go on.
///
/// A misspelled option or subcommand is reported before any other usage error,
/// with the nearest name (util/spelling.h): "hamilton: render: unknown option
/// '--frmaes'; did you mean '--frames'? (see 'hamilton render --help')".
/// A positional argument named SCENE (of `app` or of the subcommand given) must
/// name a file that opens for reading; if not, IoError "cannot read scene 'PATH':
/// REASON" with the system's words ("No such file or directory", "Permission
/// denied", "Is a directory").
std::optional<int> parseArguments(CLI::App& app, int argc, char** argv, const std::string& name,
                                  int errorCode = 2, const std::function<void()>& validate = {});

/// The usage message for an unknown option or subcommand among the arguments
/// CLI11 could not place (`remaining`), with a "did you mean" hint from `options`
/// (long names with their dashes, "--frames") or `subcommands`; "" when every
/// remaining argument looks like a value.
std::string unknownArgumentMessage(const std::vector<std::string>& remaining,
                                   const std::vector<std::string>& options,
                                   const std::vector<std::string>& subcommands);

/// Throws IoError "cannot read scene 'PATH': REASON" (the system's words) unless
/// `path` is a file that opens for reading.
void checkSceneReadable(const std::string& path);

/// The frames `--frames LIST` asks for (util/frames.h), or without it the scene's
/// default (its animation range, or frame 1 of a still). Frames outside an animated
/// scene's range are rendered (tracks hold their end values there) with one
/// warning line on stderr that gives the range.
std::vector<int> framesToRender(const Scene& scene, const std::string& frameList);

/// The warning framesToRender prints for `frames` (with the option's text `list`),
/// or "" when every frame lies in the animation range or the scene is a still.
std::string framesOutsideRangeWarning(const Scene& scene, const std::string& list, const std::vector<int>& frames);

/// `s` as one shell word: as it is when it holds only safe characters, else in
/// single quotes; with control characters, as bash's $'...' with each as \xNN.
std::string shellQuote(const std::string& s);

/// The command as it was run: `hamilton` and the arguments, each quoted for the
/// shell (to run it again).
std::string commandLine(int argc, char** argv);

/// The command that resumes an interrupted run: the same arguments plus --resume
/// (once), each quoted for the shell.
std::string resumeCommand(int argc, char** argv);

} // namespace hamilton::cli
