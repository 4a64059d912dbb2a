// Gravity sweeps (the reference tables): the cases of a sweep, the outcome of one case, the
// injected case runner, and the per-g table aggregated over seeds (docs/tables.md).
// Context: host only (allocates, may throw). Thread-safety: plain data, no shared state.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dosekit/flight/units.hpp"

namespace dosekit::dem {

/// One case of a sweep: everything that makes its result. Two specs with equal key() are the
/// same case (the store's UNIQUE key), so the key holds every input in canonical text.
struct CaseSpec {
  std::string scenario;                          ///< "hopper", "slot", "silo" ...
  std::map<std::string, std::string> run_flags;  ///< run options as for `dem run` (sorted)
  double g_m_s2 = flight::kG0;                   ///< gravity magnitude (m/s^2)
  std::uint64_t seed = 1;                        ///< random seed of the packing

  /// Canonical "name=value;..." text of run_flags (sorted by name).
  [[nodiscard]] std::string flags_text() const;
  /// Canonical unique key: "scenario=S;flags={...};g=<%.17g>;seed=N".
  [[nodiscard]] std::string key() const;
};

/// The result of one case, as the store keeps it.
struct CaseOutcome {
  double mass_rate_kg_s = std::numeric_limits<double>::quiet_NaN();  ///< steady rate (kg/s)
  double mass_rate_ci95_kg_s =
      std::numeric_limits<double>::quiet_NaN();  ///< the run's own fit interval (kg/s)
  std::optional<double> t_empty_s;  ///< emptying time (s); none if it jammed or hit the time limit
  bool jammed = false;              ///< discharge stopped with the gate open
  std::int64_t particles = 0;       ///< particle count of the run
  double wall_s = 0.0;              ///< wall-clock time of the run (s)
  std::string inputs_json = "{}";   ///< the fully resolved inputs of the run (JSON object text)
  std::string result_json = "{}";   ///< the run's whole result (JSON object text)
};

/// Runs one case. Injected so that the sweep machinery is testable without the DEM engine.
/// May throw std::exception on a refused configuration; the sweep then stops (nothing stored).
using CaseRunner = std::function<CaseOutcome(const CaseSpec&)>;

/// Every (g, seed) case of a sweep, g-major, seeds 1..seeds (or seed_base..).
[[nodiscard]] std::vector<CaseSpec> plan_cases(const std::string& scenario,
                                               const std::map<std::string, std::string>& run_flags,
                                               const std::vector<double>& g_levels_m_s2,
                                               std::int64_t seeds, std::uint64_t seed_base = 1);

/// One row of the reference table (one g level, aggregated over seeds).
struct TableRow {
  double g_m_s2 = 0.0;
  /// Mean steady mass rate over the runs that did not jam and had a steady window (kg/s); 0
  /// when every run jammed, NaN when runs flowed but none had a steady rate.
  double mass_rate_kg_s = 0.0;
  /// Half-width of the 95 % Student-t interval of that mean (kg/s); NaN with < 2 flowing runs.
  double mass_rate_ci95_kg_s = std::numeric_limits<double>::quiet_NaN();
  /// Mean emptying time over the runs that emptied (s); NaN when none did.
  double t_empty_s = std::numeric_limits<double>::quiet_NaN();
  double jam_fraction = 0.0;  ///< jammed runs / runs
  std::int64_t runs = 0;      ///< finished runs at this g
};

/// A finished case: its spec and outcome.
struct FinishedCase {
  CaseSpec spec;
  CaseOutcome outcome;
};

/// Groups cases by g (in order of first appearance) and aggregates over seeds in the order
/// given, so the table does not depend on which process ran which case or when.
[[nodiscard]] std::vector<TableRow> aggregate_table(const std::vector<FinishedCase>& cases);

/// Two-sided 95 % Student-t quantile t_{0.975, dof} (GSL); dof >= 1.
[[nodiscard]] double student_t975(std::int64_t dof);

/// CSV header of the reference table (the contract with `dosekit table-header`).
inline constexpr const char* kTableCsvHeader =
    "g_m_s2,mass_rate_kg_s,mass_rate_ci95_kg_s,t_empty_s,jam_fraction,runs";

/// Writes the table as CSV (17 significant digits; an undefined value is written "nan").
/// Throws std::runtime_error if the file cannot be written.
void write_table_csv(const std::string& path, const std::vector<TableRow>& rows);

}  // namespace dosekit::dem
