// Ground table loading and interpolation.
#include "dosekit/hil/ground_table.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#ifndef DOSEKIT_HIL_DATA_DIR
#error "DOSEKIT_HIL_DATA_DIR must be defined by hil_sim/CMakeLists.txt"
#endif

namespace dosekit::hil {
namespace {

constexpr const char* kHeader =
    "g_m_s2,mass_rate_kg_s,mass_rate_ci95_kg_s,t_empty_s,jam_fraction,runs";

std::string strip(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c != ' ' && c != '\t' && c != '\r') out.push_back(c);
  }
  return out;
}

}  // namespace

GroundTable::GroundTable(std::vector<TableRow> rows, std::string origin)
    : m_rows(std::move(rows)), m_origin(std::move(origin)) {
  if (m_rows.size() < 2) throw TableError(m_origin + ": a table needs at least two rows");
  for (std::size_t i = 0; i < m_rows.size(); ++i) {
    const auto& r = m_rows[i];
    const std::string where = m_origin + ": row " + std::to_string(i + 1);
    if (!std::isfinite(r.g_m_s2) || !(r.g_m_s2 > 0.0))
      throw TableError(where + ": g_m_s2 must be > 0");
    if (!std::isfinite(r.mass_rate_kg_s) || r.mass_rate_kg_s < 0.0) {
      throw TableError(where + ": mass_rate_kg_s must be >= 0");
    }
    if (i > 0 && !(r.g_m_s2 > m_rows[i - 1].g_m_s2)) {
      throw TableError(where + ": g_m_s2 must increase strictly");
    }
  }
}

GroundTable GroundTable::from_csv(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw TableError(path + ": cannot open");
  std::stringstream ss;
  ss << f.rdbuf();
  return from_csv_text(ss.str(), path);
}

GroundTable GroundTable::from_csv_text(const std::string& text, const std::string& origin) {
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool header = false;
  std::vector<TableRow> rows;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string s = strip(line);
    if (s.empty() || s[0] == '#') continue;
    const std::string where = origin + ":" + std::to_string(line_no);
    if (!header) {
      if (s != kHeader)
        throw TableError(where + ": expected the header '" + std::string(kHeader) + "'");
      header = true;
      continue;
    }
    double v[6];
    const char* p = s.c_str();
    for (int k = 0; k < 6; ++k) {
      char* end = nullptr;
      errno = 0;
      v[k] = std::strtod(p, &end);
      if (end == p || errno == ERANGE || !std::isfinite(v[k])) {
        throw TableError(where + ": field " + std::to_string(k + 1) + " is not a finite number");
      }
      p = end;
      if (k < 5) {
        if (*p != ',') throw TableError(where + ": expected 6 comma-separated fields");
        ++p;
      }
    }
    if (*p != '\0') throw TableError(where + ": expected 6 comma-separated fields");
    TableRow r{v[0], v[1], v[2], v[3], v[4], v[5]};
    if (!(r.g_m_s2 > 0.0)) throw TableError(where + ": g_m_s2 must be > 0");
    if (r.mass_rate_kg_s < 0.0) throw TableError(where + ": mass_rate_kg_s must be >= 0");
    if (!rows.empty() && !(r.g_m_s2 > rows.back().g_m_s2)) {
      throw TableError(where + ": g_m_s2 must increase strictly");
    }
    rows.push_back(r);
  }
  if (!header) throw TableError(origin + ": empty table");
  return GroundTable(std::move(rows), origin);
}

std::string GroundTable::shipped_path() {
  return std::string(DOSEKIT_HIL_DATA_DIR) + "/flow_table_beverloo.csv";
}

GroundTable GroundTable::shipped() {
  return from_csv(shipped_path());
}

double GroundTable::mass_rate_kg_s(double g) const {
  if (!(g > 0.0)) return 0.0;
  const auto& first = m_rows.front();
  const auto& last = m_rows.back();
  if (g <= first.g_m_s2) return first.mass_rate_kg_s * std::sqrt(g / first.g_m_s2);
  if (g >= last.g_m_s2) return last.mass_rate_kg_s * std::sqrt(g / last.g_m_s2);
  std::size_t i = 0;
  while (m_rows[i + 1].g_m_s2 < g) ++i;
  const auto& a = m_rows[i];
  const auto& b = m_rows[i + 1];
  const double w = (g - a.g_m_s2) / (b.g_m_s2 - a.g_m_s2);
  return a.mass_rate_kg_s + w * (b.mass_rate_kg_s - a.mass_rate_kg_s);
}

}  // namespace dosekit::hil
