// A ground reference table (ground_dem / sweep output, or the model table shipped in
// hil_sim/data/): mass flow against gravity. CSV columns
// `g_m_s2,mass_rate_kg_s,mass_rate_ci95_kg_s,t_empty_s,jam_fraction,runs`.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace dosekit::hil {

class TableError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TableRow {
  double g_m_s2 = 0.0;
  double mass_rate_kg_s = 0.0;
  double mass_rate_ci95_kg_s = 0.0;
  double t_empty_s = 0.0;
  double jam_fraction = 0.0;
  double runs = 0.0;
};

class GroundTable {
 public:
  /// Rows: at least two, g > 0 strictly increasing, rates >= 0, finite (TableError).
  explicit GroundTable(std::vector<TableRow> rows, std::string origin = "table");
  static GroundTable from_csv(const std::string& path);
  static GroundTable from_csv_text(const std::string& text, const std::string& origin);
  /// The table shipped with the bench: hil_sim/data/flow_table_beverloo.csv (source-tree path).
  static GroundTable shipped();
  /// Path of the shipped CSV in the source tree (for the flight side, which reads it too).
  static std::string shipped_path();

  /// Mass flow at gravity g along the hopper axis (kg/s): linear between rows; below the
  /// first row and above the last the sqrt(g) law of Beverloo and Kirya from the end row;
  /// 0 for g <= 0 (nothing drives the grains out).
  [[nodiscard]] double mass_rate_kg_s(double g_m_s2) const;
  [[nodiscard]] const std::vector<TableRow>& rows() const { return m_rows; }
  [[nodiscard]] const std::string& origin() const { return m_origin; }

 private:
  std::vector<TableRow> m_rows;
  std::string m_origin;
};

}  // namespace dosekit::hil
