// Command-line options for `dosekit <command>`: `--name value` pairs and `--flag`s.
// Every accessor validates strictly and throws UsageError naming the option; main() turns a
// UsageError into one line on stderr and exit code 2 (the CLI contract in DESIGN.md).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace dosekit::cli {

/// Bad or missing command-line input. what() is the whole one-line message.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses a double strictly (whole string, finite); throws UsageError naming `what`.
double parse_double(const std::string& text, const std::string& what);
/// Parses a signed 64-bit integer strictly; throws UsageError naming `what`.
std::int64_t parse_int(const std::string& text, const std::string& what);
/// Comma-separated list of doubles ("1.62,3.71,9.81").
std::vector<double> parse_double_list(const std::string& text, const std::string& what);

class Args {
 public:
  /// `argv` holds the options after the command words. `flags` names the options that take no
  /// value (e.g. {"json", "quick"}); anything else that starts with "--" takes one value.
  /// Positional (non "--") words are kept in order.
  Args(const std::vector<std::string>& argv, const std::set<std::string>& flags);

  [[nodiscard]] bool flag(const std::string& name);
  [[nodiscard]] bool has(const std::string& name) const { return m_values.count(name) != 0; }

  [[nodiscard]] std::optional<std::string> opt_string(const std::string& name);
  [[nodiscard]] std::string get_string(const std::string& name, const std::string& fallback);
  [[nodiscard]] std::string req_string(const std::string& name);

  [[nodiscard]] std::optional<double> opt_double(const std::string& name);
  [[nodiscard]] double get_double(const std::string& name, double fallback);
  [[nodiscard]] double req_double(const std::string& name);
  /// As req/get_double, and also > 0 (message "--name must be > 0, got ...").
  [[nodiscard]] double req_positive(const std::string& name);
  [[nodiscard]] double get_positive(const std::string& name, double fallback);

  [[nodiscard]] std::optional<std::int64_t> opt_int(const std::string& name);
  [[nodiscard]] std::int64_t get_int(const std::string& name, std::int64_t fallback);

  /// One of `choices`; message lists them.
  [[nodiscard]] std::string get_choice(const std::string& name, const std::string& fallback,
                                       const std::vector<std::string>& choices);

  [[nodiscard]] const std::vector<std::string>& positional() const { return m_positional; }

  /// Throws UsageError for any option given but never asked for ("unknown option --foo").
  void finish() const;

 private:
  std::map<std::string, std::string> m_values;
  std::set<std::string> m_flags_given;
  std::set<std::string> m_flag_names;
  mutable std::set<std::string> m_used;
  std::vector<std::string> m_positional;
};

}  // namespace dosekit::cli
