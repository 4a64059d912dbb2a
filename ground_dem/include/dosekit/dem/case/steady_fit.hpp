// Steady discharge rate: least-squares line through the discharged-mass curve over its
// steady part (between two fractions of the final discharged mass), with the 95 % confidence
// half-width of the slope from Student's t (n - 2 degrees of freedom).
#pragma once

#include <cstddef>
#include <optional>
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

}  // namespace dosekit::dem
