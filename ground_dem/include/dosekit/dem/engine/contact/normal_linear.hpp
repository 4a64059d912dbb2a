// Linear spring-dashpot normal force (Cundall & Strack 1979; the paper's Table 1 model).
// F_n = k_n delta - gamma_n v_n, gamma_n = 2 beta sqrt(m* k_n), beta = -ln e / sqrt(pi^2 + ln^2 e):
// for this law the restitution measured when the overlap returns to zero is exactly e.
#pragma once

#include <cmath>
#include <numbers>

namespace dosekit::dem {

/// beta(e) of the spring-dashpot: 0 for e = 1 (elastic), grows as e falls.
inline double damping_ratio_from_restitution(double e) {
  if (e >= 1.0) return 0.0;
  const double l = std::log(e);
  return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

struct NormalLinear {
  double k_n = 1e4;   ///< (N/m)
  double k_t = 1e4;   ///< tangential stiffness handed to the tangential model (N/m)
  double beta = 0.0;  ///< damping ratio from restitution
  /// false: no dashpot on the tangential spring (LAMMPS gran/hooke/history dampflag = 0).
  bool tangential_damping = true;

  struct Out {
    double f_n;      ///< normal force, positive = repulsive (N)
    double k_t;      ///< tangential stiffness at this overlap (N/m)
    double gamma_t;  ///< tangential damping (N s/m)
  };
  /// `overlap_m` > 0, `v_n` = (v_i - v_j) . n (negative while approaching), m* and R* effective.
  [[nodiscard]] Out eval(double overlap_m, double v_n, double m_eff, double /*r_eff*/) const {
    const double gamma_n = 2.0 * beta * std::sqrt(m_eff * k_n);
    // k_t = k_n (Table 1, the default): the same value without a second square root.
    const double gamma_t = !tangential_damping ? 0.0
                           : k_t == k_n        ? gamma_n
                                               : 2.0 * beta * std::sqrt(m_eff * k_t);
    return {k_n * overlap_m - gamma_n * v_n, k_t, gamma_t};
  }
};

}  // namespace dosekit::dem
