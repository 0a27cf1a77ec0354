// The `twip sweep` and `twip roa` subcommands (set-up and execution), kept out of main.cpp.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <optional>

namespace twip::cli {

struct SweepCommands;

/// Adds the subcommands to `app`; the returned object holds their parsed options.
std::shared_ptr<SweepCommands> AddSweepCommands(CLI::App& app);

/// Runs the subcommand of `cmds` that was given on the command line and returns its exit code;
/// nullopt when none of them was given. Errors are printed here: 2 for bad input (sweep file,
/// scenario, options; nothing written), 1 when a run or an output failed, 130 when interrupted.
std::optional<int> RunSweepCommands(const SweepCommands& cmds);

}  // namespace twip::cli
