// The `dosekit` command registry. Each command lives in its own src/cmd_*.cpp and registers
// itself with DOSEKIT_COMMAND; main() dispatches on the longest matching command words
// ("dem run" before "dem").
#pragma once

#include <string>
#include <vector>

#include "dosekit/cli/args.hpp"
#include "dosekit/cli/json.hpp"

namespace dosekit::cli {

/// A command gets the words after its name; returns the process exit code. It throws
/// UsageError for bad input (→ exit 2, one line on stderr, nothing on stdout).
using CommandFn = int (*)(const std::vector<std::string>& args);

struct Command {
  std::string name;     ///< "kirya", "dem run"
  std::string summary;  ///< one line for `dosekit --help`
  CommandFn run;
};

bool register_command(Command cmd);
const std::vector<Command>& commands();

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
/// DOSEKIT_COMMAND("kirya", "Kirya flow rate (eq 18)", run_kirya);
#define DOSEKIT_COMMAND(name, summary, fn)                                    \
  static const bool DOSEKIT_CLI_CONCAT(dosekit_cmd_registered_, __LINE__) = \
      ::dosekit::cli::register_command(::dosekit::cli::Command{name, summary, fn})
