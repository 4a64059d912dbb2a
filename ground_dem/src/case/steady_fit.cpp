#include "dosekit/dem/case/steady_fit.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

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

namespace {

// Discharged mass at time t: the curve is a staircase rising at each point.
double mass_at(const std::vector<std::pair<double, double>>& curve, double t) {
  const auto it = std::upper_bound(curve.begin(), curve.end(), t,
                                   [](double x, const auto& p) { return x < p.first; });
  return it == curve.begin() ? 0.0 : std::prev(it)->second;
}

std::string fixed(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

}  // namespace

SteadySearch find_steady_window(const std::vector<std::pair<double, double>>& curve,
                                const SteadyOptions& o) {
  SteadySearch out;
  if (curve.empty()) {
    out.reason = "no grain left through the outlet";
    return out;
  }
  const double a = o.t_from_s;
  const double b = std::min(o.t_to_s, curve.back().first);
  if (!(b > a)) {
    out.reason =
        o.t_to_s <= a
            ? "the bed was less than 2 D deep before the start-up transient "
              "ended (t = " +
                  fixed(a) + " s)"
            : "the discharge ended before the start-up transient did (t = " + fixed(a) + " s)";
    return out;
  }
  const double grains = (mass_at(curve, b) - mass_at(curve, a)) / o.grain_mass_kg;
  const auto bins = static_cast<std::size_t>(grains / static_cast<double>(o.grains_per_bin));
  if (bins < o.min_bins) {
    out.reason = "only " + fixed(grains) + " grains left in [" + fixed(a) + ", " + fixed(b) +
                 "] s, after the start-up transient" +
                 (o.t_to_s < curve.back().first ? " and while the bed was 2 D deep" : "") +
                 "; a window needs " + std::to_string(o.min_bins * o.grains_per_bin);
    return out;
  }
  const double width = (b - a) / static_cast<double>(bins);
  std::vector<double> rate(bins), centre(bins);
  for (std::size_t k = 0; k < bins; ++k) {
    const double t0 = a + width * static_cast<double>(k);
    rate[k] = (mass_at(curve, t0 + width) - mass_at(curve, t0)) / width;
    centre[k] = t0 + 0.5 * width;
  }
  struct Best {
    std::size_t lo = 0, n = 0;
    double trend = 0.0;
  } best;
  for (std::size_t n = bins; n >= o.min_bins && best.n == 0; --n) {
    for (std::size_t lo = 0; lo + n <= bins; ++lo) {
      std::vector<std::pair<double, double>> pts;
      for (std::size_t k = lo; k < lo + n; ++k) pts.emplace_back(centre[k], rate[k]);
      const std::optional<LineFit> f = fit_line(pts);
      double mean = 0.0;
      for (const auto& p : pts) mean += p.second;
      mean /= static_cast<double>(n);
      if (!f || !(mean > 0.0)) continue;
      const double span = width * static_cast<double>(n);
      const double trend = f->slope * span / mean;
      const double half = f->slope_ci95 * span / mean;
      if (std::abs(trend) - half > o.max_trend_rel) continue;
      if (best.n == 0 || std::abs(trend) < std::abs(best.trend)) best = {lo, n, trend};
    }
  }
  if (best.n == 0) {
    out.reason = "every window of >= " + std::to_string(o.min_bins) +
                 " bins shows a trend in the "
                 "rate beyond " +
                 fixed(100.0 * o.max_trend_rel) + " %";
    return out;
  }
  SteadyWindow w;
  w.t_start_s = a + width * static_cast<double>(best.lo);
  w.t_end_s = w.t_start_s + width * static_cast<double>(best.n);
  const double mass = mass_at(curve, w.t_end_s) - mass_at(curve, w.t_start_s);
  w.grains = static_cast<std::size_t>(std::lround(mass / o.grain_mass_kg));
  w.mass_rate_kg_s = mass / (w.t_end_s - w.t_start_s);
  double ss = 0.0;
  for (std::size_t k = best.lo; k < best.lo + best.n; ++k) {
    ss += (rate[k] - w.mass_rate_kg_s) * (rate[k] - w.mass_rate_kg_s);
  }
  const double dof = static_cast<double>(best.n - 1);
  w.mass_rate_ci95_kg_s =
      gsl_cdf_tdist_Pinv(0.975, dof) * std::sqrt(ss / dof / static_cast<double>(best.n));
  w.trend_rel = best.trend;
  out.window = w;
  return out;
}

}  // namespace dosekit::dem
