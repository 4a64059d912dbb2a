// The `dosekit` command registry. Each command lives in its own src/cmd_*.cpp and registers
// itself with DOSEKIT_COMMAND: a function that declares the command's options on its CLI11
// subcommand ("dem run" is subcommand `run` of `dem`) and returns what runs it once the command
// line has parsed. main() builds the CLI::App from the registry, so adding a command is adding
// a file.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dosekit/cli/json.hpp"
#include "dosekit/cli/options.hpp"

namespace dosekit::cli {

/// Runs a parsed command; returns the process exit code. It throws UsageError for bad input
/// found after parsing (-> exit 2, one line on stderr, nothing on stdout).
using RunFn = std::function<int()>;
/// Declares a command's options on `app` (bound to state the returned RunFn owns). A command
/// that only groups subcommands ("packet") returns an empty RunFn.
using SetupFn = RunFn (*)(CLI::App& app);

struct Command {
  std::string name;     ///< "kirya", "dem run"
  std::string summary;  ///< one line for `dosekit --help` and the command's own --help
  SetupFn setup;
};

bool register_command(Command cmd);
const std::vector<Command>& commands();

/// Adds every registered command to `root` (intermediate words such as "dem" become groups)
/// and returns the run function of each command's subcommand.
std::map<const CLI::App*, RunFn> add_commands(CLI::App& root);

/// Prints a result: with --json exactly one JSON object on stdout; otherwise "key  value" lines.
void emit(const Json& result, bool json);

/// True when stderr is a terminal (long commands print progress only then).
bool stderr_is_terminal();

/// Overwrites one progress line on stderr when it is a terminal; no-op otherwise.
void progress(const std::string& line);
/// Ends the progress line (newline) if one was printed.
void progress_done();

}  // namespace dosekit::cli

#define DOSEKIT_CLI_CONCAT2(a, b) a##b
#define DOSEKIT_CLI_CONCAT(a, b) DOSEKIT_CLI_CONCAT2(a, b)
/// DOSEKIT_COMMAND("kirya", "Kirya flow rate (eq 18)", setup_kirya);
#define DOSEKIT_COMMAND(name, summary, setup)                               \
  static const bool DOSEKIT_CLI_CONCAT(dosekit_cmd_registered_, __LINE__) = \
      ::dosekit::cli::register_command(::dosekit::cli::Command{name, summary, setup})
