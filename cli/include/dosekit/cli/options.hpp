// Command-line options of `dosekit <command>`, declared on CLI11 subcommands (CLI::App).
// Numbers are read strictly (the whole word, finite, base 10) by the helpers here rather than by
// CLI11's own conversion, so that a value given reads back as exactly the double strtod makes of
// it; their range checks are CLI::Validators declared on the option. main() turns any CLI11
// parse error or UsageError into one line on stderr and exit code 2 (docs/architecture.md, "The CLI
// contract").
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace dosekit::cli {

/// Bad or missing command-line input found after parsing. what() is the whole one-line message.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses a double strictly (whole string, finite); throws UsageError "<what>: expected ...".
double parse_double(const std::string& text, const std::string& what);
/// Parses a signed 64-bit base-10 integer strictly; throws UsageError naming `what`.
std::int64_t parse_int(const std::string& text, const std::string& what);
/// Comma-separated list of doubles ("1.62,3.71,9.81"), each as parse_double.
std::vector<double> parse_double_list(const std::string& text, const std::string& what);

/// The shortest text that reads back as `v` (std::to_chars), for messages; "nan"/"inf" as such.
std::string format_number(double v);

/// Validators of an option's text. Range messages start with "must ": main() prints a failed
/// one as "--name must be > 0, got -1".
namespace check {
/// A finite number (parse_double's rules).
CLI::Validator number();
/// A base-10 integer (parse_int's rules).
CLI::Validator integer();
CLI::Validator positive();      ///< > 0
CLI::Validator non_negative();  ///< >= 0
/// lo <= x <= hi, or lo < x < hi with `open`.
CLI::Validator in_range(double lo, double hi, bool open = false);
/// lo <= x < hi.
CLI::Validator half_open(double lo, double hi);
/// An integer >= lo.
CLI::Validator at_least(std::int64_t lo);
/// A comma-separated list of numbers, each > 0.
CLI::Validator positive_list();
}  // namespace check

/// `--name NUM` read into `target` (its value is the default shown by --help).
CLI::Option* add_double(CLI::App& app, const std::string& name, double& target,
                        const std::string& description);
/// `--name NUM` that may be absent.
CLI::Option* add_double(CLI::App& app, const std::string& name, std::optional<double>& target,
                        const std::string& description);
/// `--name INT` (base 10) into `target`.
CLI::Option* add_int(CLI::App& app, const std::string& name, std::int64_t& target,
                     const std::string& description);
CLI::Option* add_int(CLI::App& app, const std::string& name, std::optional<std::int64_t>& target,
                     const std::string& description);
/// `--name TEXT` that may be absent.
CLI::Option* add_string(CLI::App& app, const std::string& name, std::optional<std::string>& target,
                        const std::string& description);
/// `--json`: exactly one JSON object on stdout.
CLI::Option* add_json_flag(CLI::App& app, bool& target);

/// The one-line message of a CLI11 parse error, naming the option ("unknown option --bogus",
/// "--g must be > 0, got -1", "--g is required"). `app` is the root the error came from.
std::string parse_error_message(const CLI::App& root, const CLI::ParseError& e);

/// The words of the deepest subcommand that was parsed ("dem run"), "" for the root.
std::string parsed_command(const CLI::App& root);
/// That subcommand itself (the root when none).
const CLI::App& parsed_app(const CLI::App& root);

}  // namespace dosekit::cli
