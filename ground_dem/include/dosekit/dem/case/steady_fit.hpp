// Steady discharge rate. find_steady_window: the code's choice of the steady stretch of a
// discharge (after the start-up transient, while the bed is deep enough, no trend in the rate
// beyond 2 %), its rate and the rate's 95 % interval. steady_rate_fit: the older least-squares
// line between two fractions of the discharged mass, kept for transient runs.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace dosekit::dem {

struct LineFit {
  double slope = 0.0;       ///< (kg/s)
  double intercept = 0.0;   ///< (kg)
  double slope_ci95 = 0.0;  ///< half-width (kg/s)
  std::size_t n = 0;
  double t0 = 0.0, t1 = 0.0;
};

/// Ordinary least squares with the t-based CI of the slope; nullopt for < 3 points or no spread.
std::optional<LineFit> fit_line(const std::vector<std::pair<double, double>>& pts);

/// Fit over the points whose mass lies in [lo, hi] x (final discharged mass).
/// The points of a cumulative curve are serially correlated, so the CI is a lower bound on the
/// true uncertainty (docs/ground_dem.md says so; replicate seeds for a real error bar).
std::optional<LineFit> steady_rate_fit(const std::vector<std::pair<double, double>>& curve,
                                       double lo, double hi);

/// A steady window of a discharge: times after the gate opened.
struct SteadyWindow {
  double t_start_s = 0.0;
  double t_end_s = 0.0;
  std::size_t grains = 0;            ///< grains discharged in the window
  double mass_rate_kg_s = 0.0;       ///< discharged mass in the window / its length
  double mass_rate_ci95_kg_s = 0.0;  ///< 95 % half-width from the spread of the bins' rates
  double trend_rel = 0.0;            ///< fitted change of the rate across the window / the rate
};

/// What find_steady_window looks at.
struct SteadyOptions {
  double t_from_s = 0.0;  ///< the start-up transient ends here (s after opening)
  /// A draining bed is at least 2 D deep until here; +inf under a constant head.
  double t_to_s = std::numeric_limits<double>::infinity();
  double grain_mass_kg = 0.0;       ///< mean grain mass: counts grains and sizes the bins
  double max_trend_rel = 0.02;      ///< a trend beyond this is not steady
  std::size_t grains_per_bin = 25;  ///< mean grains a bin holds
  std::size_t min_bins = 12;        ///< the shortest window
};

struct SteadySearch {
  std::optional<SteadyWindow> window;
  std::string reason;  ///< why no window qualified; empty when one did
};

/// The longest window of whole bins in [t_from_s, min(t_to_s, last discharge)] whose rate
/// shows no trend beyond max_trend_rel: the bins (equal width, grains_per_bin grains on
/// average) give rates r_k; a least-squares line through them over the window gives the
/// trend (its slope x the window's length / the mean rate) and the trend's 95 % half-width
/// (Student's t, n - 2); a window qualifies when |trend| - half-width <= max_trend_rel, i.e.
/// when the data do not show a trend beyond it. Of equally long windows the one with the
/// smallest |trend| wins. The rate's interval treats the bins as independent samples (t,
/// n - 1): grains leave one at a time, so neighbouring bins share no grain.
[[nodiscard]] SteadySearch find_steady_window(const std::vector<std::pair<double, double>>& curve,
                                              const SteadyOptions& options);

}  // namespace dosekit::dem
