// The sweep file (SWEEP.toml): what `dosekit dem sweep --config` reads. Every key is checked;
// an unknown key or a wrong type is refused with the file, line and key named.
//
//   scenario = "fig8"            # as `dem run --scenario`
//   g = [1.62, 3.71, 9.81]       # gravity levels (m/s^2), each > 0
//   seeds = 3                    # seeds per g level (seed_base .. seed_base + seeds - 1)
//   seed_base = 1
//   db = "results.sqlite"
//   export = "table.csv"         # also writes table.json beside it
//   beverloo_k = 1.5             # k of the Beverloo fit
//   [run]                        # case inputs: CaseConfig field names, as in a `dem run` TOML
//   particles = 600
//   diameter_m = 1.0e-3
//
// Context: host only.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace dosekit::dem {

/// A bad sweep file. what() is one line: "FILE:LINE: message naming the key".
class SweepConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SweepConfig {
  std::optional<std::string> scenario;
  std::optional<std::vector<double>> g_levels_m_s2;
  std::optional<std::int64_t> seeds;
  std::optional<std::int64_t> seed_base;
  std::optional<std::string> db;
  std::optional<std::string> export_csv;
  std::optional<double> beverloo_k;
  /// [run]: CaseConfig field name → canonical value text.
  std::map<std::string, std::string> run_flags;
  /// [run] keys → their line, for error messages of later checks.
  std::map<std::string, std::int64_t> run_flag_lines;
};

/// Reads SWEEP.toml. `allowed_run_flags` lists the names accepted in [run] (CaseConfig fields).
/// Throws SweepConfigError naming the file, line and key.
[[nodiscard]] SweepConfig load_sweep_toml(const std::string& path,
                                          const std::set<std::string>& allowed_run_flags);

/// Canonical text of a run option value: a number is rewritten with %.17g (so "1e-3" and
/// "0.001" are the same case), anything else is kept as given.
[[nodiscard]] std::string canonical_value(const std::string& text);

}  // namespace dosekit::dem
