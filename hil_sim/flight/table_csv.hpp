// The flight side's reader of the ground table CSV (g_m_s2,mass_rate_kg_s,...: the first two
// columns), C stdio only, no heap. dosekit-flight loads its table with it; the bench uses the
// same reader to send a Cortex-M7 image the same doubles (flight_loop.hpp, FlightTableChunk),
// so both flight sides configure FlowTable from identical values.
#pragma once

#include <array>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "dosekit/flight/flow_table.hpp"

namespace dosekit::flight_host {

struct TableCsv {
  std::array<double, dosekit::flight::kMaxTablePoints> g_m_s2{};
  std::array<double, dosekit::flight::kMaxTablePoints> rate_kg_s{};
  std::size_t rows = 0;
};

/// Reads `path` into `t`. False with a one-line reason in `why` (naming the file and line).
inline bool read_table_csv(const char* path, TableCsv& t, char* why, std::size_t why_size) {
  std::FILE* f = std::fopen(path, "r");
  if (f == nullptr) {
    std::snprintf(why, why_size, "cannot open table %s", path);
    return false;
  }
  t.rows = 0;
  char line[512];
  int line_no = 0;
  bool header = false;
  bool ok = true;
  while (std::fgets(line, sizeof line, f) != nullptr) {
    ++line_no;
    if (line[0] == '#' || line[0] == '\n' || line[0] == '\r') continue;
    if (!header) {
      header = true;
      if (std::strncmp(line, "g_m_s2,mass_rate_kg_s", 21) != 0) {
        std::snprintf(why, why_size, "table header must start with g_m_s2,mass_rate_kg_s: %s",
                      path);
        ok = false;
        break;
      }
      continue;
    }
    char* end = nullptr;
    const double gv = std::strtod(line, &end);
    if (end == line || *end != ',') {
      std::snprintf(why, why_size, "%s:%d: bad g_m_s2", path, line_no);
      ok = false;
      break;
    }
    char* p = end + 1;
    const double rv = std::strtod(p, &end);
    if (end == p) {
      std::snprintf(why, why_size, "%s:%d: bad mass_rate_kg_s", path, line_no);
      ok = false;
      break;
    }
    if (t.rows == t.g_m_s2.size()) {
      std::snprintf(why, why_size, "table has more than 64 rows: %s", path);
      ok = false;
      break;
    }
    t.g_m_s2[t.rows] = gv;
    t.rate_kg_s[t.rows] = rv;
    ++t.rows;
  }
  std::fclose(f);
  return ok;
}

}  // namespace dosekit::flight_host
