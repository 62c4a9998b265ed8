#pragma once
/// \file arguments.h
/// Argument parsing shared by the subcommands (CLI11).

#include <CLI/CLI.hpp>

#include <functional>
#include <optional>
#include <string>

namespace hamilton::cli {

/// Parses argv into `app`, then runs `validate` (which may throw CLI::ParseError).
/// Returns the exit code to return at once — 0 after printing --help to stdout,
/// `errorCode` after a usage error, reported on stderr as
/// "hamilton: NAME: message (see 'hamilton NAME --help')" — or nothing when the
/// command should go on.
std::optional<int> parseArguments(CLI::App& app, int argc, char** argv, const std::string& name,
                                  int errorCode = 2, const std::function<void()>& validate = {});

} // namespace hamilton::cli
