#include "dosekit/dem/case/steady_fit.hpp"

#include <gsl/gsl_cdf.h>

#include <cmath>

namespace dosekit::dem {

std::optional<LineFit> fit_line(const std::vector<std::pair<double, double>>& pts) {
  const std::size_t n = pts.size();
  if (n < 3) return std::nullopt;
  double mt = 0.0, mm = 0.0;
  for (const auto& [t, m] : pts) {
    mt += t;
    mm += m;
  }
  mt /= static_cast<double>(n);
  mm /= static_cast<double>(n);
  double stt = 0.0, stm = 0.0;
  for (const auto& [t, m] : pts) {
    stt += (t - mt) * (t - mt);
    stm += (t - mt) * (m - mm);
  }
  if (!(stt > 0.0)) return std::nullopt;
  LineFit f;
  f.slope = stm / stt;
  f.intercept = mm - f.slope * mt;
  double sse = 0.0;
  for (const auto& [t, m] : pts) {
    const double e = m - (f.intercept + f.slope * t);
    sse += e * e;
  }
  const double dof = static_cast<double>(n - 2);
  const double se = std::sqrt(sse / dof / stt);
  f.slope_ci95 = gsl_cdf_tdist_Pinv(0.975, dof) * se;
  f.n = n;
  f.t0 = pts.front().first;
  f.t1 = pts.back().first;
  return f;
}

std::optional<LineFit> steady_rate_fit(const std::vector<std::pair<double, double>>& curve,
                                       double lo, double hi) {
  if (curve.empty()) return std::nullopt;
  const double total = curve.back().second;
  std::vector<std::pair<double, double>> pts;
  for (const auto& p : curve) {
    if (p.second >= lo * total && p.second <= hi * total) pts.push_back(p);
  }
  return fit_line(pts);
}

}  // namespace dosekit::dem
