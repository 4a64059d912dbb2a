// Fits Beverloo's correlation to a sweep, W = C·ρ_b·g^n·(D − k·d)^{5/2} (or its square / slot
// form), by GSL nonlinear
// least squares (gsl_multifit_nlinear, trust region Levenberg–Marquardt) over every flowing
// run: C with n fixed at 1/2 (the classical Beverloo C for the given k), and C with the
// exponent n of g free. Standard errors from the covariance scaled by the residual variance.
// Context: host only.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "dosekit/flight/beverloo.hpp"

namespace dosekit::dem {

/// The orifice forms of flightlib's Beverloo (flight::OrificeShape): circle, square (the
/// circle form times 4/π), 2D slot of width D and length L, W = C·ρ_b·√g·L·(D − k·d)^{3/2}.
using OrificeForm = flight::OrificeShape;

/// What the correlation needs besides g: bulk density, orifice size, grain size and k.
struct BeverlooGeometry {
  double bulk_density_kg_m3 = 0.0;  ///< ρ_b = ρ_grain·(1 − porosity) (kg/m^3)
  double orifice_m = 0.0;           ///< D: orifice diameter, square side or slot width (m)
  double grain_diameter_m = 0.0;    ///< d: mean grain diameter (m)
  double k = 1.5;                   ///< Beverloo's empty-annulus coefficient (-)
  OrificeForm form = OrificeForm::circle;
  double slot_length_m = 0.0;  ///< L of the slot form (m)
  /// The factor multiplying C·g^n: ρ_b·(D − k·d)^{5/2} (·4/π for a square), or
  /// ρ_b·L·(D − k·d)^{3/2} for a slot; flight::beverloo_mass_rate at C = 1, g = 1 m/s^2.
  [[nodiscard]] double factor() const;
};

/// One observation: gravity and a measured steady mass rate.
struct RatePoint {
  double g_m_s2 = 0.0;
  double mass_rate_kg_s = 0.0;
};

struct BeverlooFit {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::int64_t points = 0;  ///< observations used
  /// n fixed at 1/2 (needs >= 1 point; standard error needs >= 2).
  double c_half = kNaN;
  double c_half_se = kNaN;
  /// n free (needs >= 2 distinct g; standard errors need >= 3 points).
  double c_free = kNaN;
  double c_free_se = kNaN;
  double g_exponent = kNaN;
  double g_exponent_se = kNaN;
  double rms_residual_kg_s = kNaN;  ///< of the free fit (or the n = 1/2 fit if no free fit)
  std::string status = "ok";        ///< "ok", or why a fit is missing (GSL's message)
};

/// Fits the points. Points with a non-positive or non-finite rate are skipped.
/// Throws std::invalid_argument when the geometry has D <= k·d or non-positive values.
[[nodiscard]] BeverlooFit fit_beverloo(const std::vector<RatePoint>& points,
                                       const BeverlooGeometry& geometry);

}  // namespace dosekit::dem
