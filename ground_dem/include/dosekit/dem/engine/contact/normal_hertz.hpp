// Hertz-Mindlin normal and tangential stiffness with the damping of Tsuji et al. (1992) as in
// LIGGGHTS' hertz model: k_n = 4/3 Y* sqrt(R* d), S_n = 2 Y* sqrt(R* d), S_t = 8 G* sqrt(R* d),
// gamma = 2 sqrt(5/6) beta sqrt(S m*), with Y* and G* the effective moduli.
#pragma once

#include <cmath>

namespace dosekit::dem {

struct NormalHertz {
  double young_eff = 0.0;  ///< Y* = E / (2 (1 - nu^2)) for equal grains (Pa)
  double shear_eff = 0.0;  ///< G* = E / (4 (2 - nu)(1 + nu)) for equal grains (Pa)
  double beta = 0.0;

  struct Out {
    double f_n, k_t, gamma_t;
  };
  [[nodiscard]] Out eval(double overlap_m, double v_n, double m_eff, double r_eff) const {
    const double root = std::sqrt(r_eff * overlap_m);
    const double s_n = 2.0 * young_eff * root;
    const double s_t = 8.0 * shear_eff * root;
    constexpr double kSqrt56 = 0.91287092917527690;  // sqrt(5/6)
    const double gamma_n = 2.0 * kSqrt56 * beta * std::sqrt(s_n * m_eff);
    const double gamma_t = 2.0 * kSqrt56 * beta * std::sqrt(s_t * m_eff);
    const double f_el = (2.0 / 3.0) * s_n * overlap_m;  // = 4/3 Y* sqrt(R*) d^{3/2}
    return {f_el - gamma_n * v_n, s_t, gamma_t};
  }
};

}  // namespace dosekit::dem
