// Sweep cases, their canonical keys, and the per-g table aggregated over seeds.
#include "dosekit/dem/sweep/campaign.hpp"

#include <gsl/gsl_cdf.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace dosekit::dem {

namespace {

std::string g17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

std::string CaseSpec::flags_text() const {
  std::string out;
  for (const auto& [name, value] : run_flags) {  // std::map: sorted by name
    if (!out.empty()) out += ';';
    out += name + '=' + value;
  }
  return out;
}

std::string CaseSpec::key() const {
  return "scenario=" + scenario + ";flags={" + flags_text() + "};g=" + g17(g_m_s2) +
         ";seed=" + std::to_string(seed);
}

std::vector<CaseSpec> plan_cases(const std::string& scenario,
                                 const std::map<std::string, std::string>& run_flags,
                                 const std::vector<double>& g_levels_m_s2, std::int64_t seeds,
                                 std::uint64_t seed_base) {
  if (seeds < 1) throw std::invalid_argument("seeds must be >= 1");
  std::vector<CaseSpec> out;
  out.reserve(g_levels_m_s2.size() * static_cast<std::size_t>(seeds));
  for (double g : g_levels_m_s2) {
    if (!(g > 0.0) || !std::isfinite(g)) throw std::invalid_argument("g levels must be > 0");
    for (std::int64_t s = 0; s < seeds; ++s) {
      out.push_back(CaseSpec{scenario, run_flags, g, seed_base + static_cast<std::uint64_t>(s)});
    }
  }
  return out;
}

double student_t975(std::int64_t dof) {
  if (dof < 1) throw std::invalid_argument("student_t975: dof must be >= 1");
  return gsl_cdf_tdist_Pinv(0.975, static_cast<double>(dof));
}

std::vector<TableRow> aggregate_table(const std::vector<FinishedCase>& cases) {
  struct Acc {
    std::vector<double> rates;
    std::vector<double> empties;
    std::int64_t jammed = 0;
    std::int64_t runs = 0;
  };
  std::vector<double> order;
  std::vector<Acc> acc;
  for (const auto& c : cases) {
    std::size_t i = 0;
    while (i < order.size() && order[i] != c.spec.g_m_s2) ++i;
    if (i == order.size()) {
      order.push_back(c.spec.g_m_s2);
      acc.emplace_back();
    }
    Acc& a = acc[i];
    ++a.runs;
    if (c.outcome.jammed) {
      ++a.jammed;
    } else if (std::isfinite(c.outcome.mass_rate_kg_s)) {
      a.rates.push_back(c.outcome.mass_rate_kg_s);
    }
    if (c.outcome.t_empty_s && std::isfinite(*c.outcome.t_empty_s)) {
      a.empties.push_back(*c.outcome.t_empty_s);
    }
  }
  std::vector<TableRow> rows;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const Acc& a = acc[i];
    TableRow r;
    r.g_m_s2 = order[i];
    r.runs = a.runs;
    r.jam_fraction = static_cast<double>(a.jammed) / static_cast<double>(a.runs);
    const auto n = static_cast<std::int64_t>(a.rates.size());
    // Flowing runs without a steady rate (no window): the level has no reference rate.
    if (n == 0 && a.jammed < a.runs) r.mass_rate_kg_s = std::numeric_limits<double>::quiet_NaN();
    if (n > 0) {
      double sum = 0.0;
      for (double v : a.rates) sum += v;
      const double mean = sum / static_cast<double>(n);
      r.mass_rate_kg_s = mean;
      if (n > 1) {
        double ss = 0.0;
        for (double v : a.rates) ss += (v - mean) * (v - mean);
        const double sd = std::sqrt(ss / static_cast<double>(n - 1));
        r.mass_rate_ci95_kg_s = student_t975(n - 1) * sd / std::sqrt(static_cast<double>(n));
      }
    }
    if (!a.empties.empty()) {
      double sum = 0.0;
      for (double v : a.empties) sum += v;
      r.t_empty_s = sum / static_cast<double>(a.empties.size());
    }
    rows.push_back(r);
  }
  return rows;
}

void write_table_csv(const std::string& path, const std::vector<TableRow>& rows) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write table " + path);
  std::fprintf(f, "%s\n", kTableCsvHeader);
  for (const auto& r : rows) {
    std::fprintf(f, "%.17g,%.17g,%.17g,%.17g,%.17g,%lld\n", r.g_m_s2, r.mass_rate_kg_s,
                 r.mass_rate_ci95_kg_s, r.t_empty_s, r.jam_fraction,
                 static_cast<long long>(r.runs));
  }
  if (std::fclose(f) != 0) throw std::runtime_error("cannot write table " + path);
}

}  // namespace dosekit::dem
