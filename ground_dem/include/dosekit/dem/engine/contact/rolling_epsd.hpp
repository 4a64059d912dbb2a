// Rolling resistance, elastic-plastic spring-dashpot without damping (LIGGGHTS "epsd2",
// Wensrich & Katterfeld 2012): the torque grows as a spring on the relative rolling angle,
// M_r += -k_r w_roll dt with k_r = 2.25 k_n mu_r^2 R*^2, capped at mu_r R* |F_n|. A grain
// rolling on a plane then decelerates at mu_r g / (1 + I/(m R^2)) and comes to rest.
#pragma once

#include "dosekit/dem/engine/vec3.hpp"

namespace dosekit::dem {

struct RollingEpsd {
  double mu_r = 0.0;

  /// `m_roll` is the stored torque on grain i (N m), updated in place; `w_rel` = w_i - w_j.
  [[nodiscard]] Vec3 eval(Vec3& m_roll, Vec3 n, Vec3 w_rel, double f_n_abs, double k_n,
                          double r_eff, double dt) const {
    if (mu_r <= 0.0) return {};
    const Vec3 w_roll = w_rel - dot(w_rel, n) * n;  // twisting is not resisted
    const double k_r = 2.25 * k_n * mu_r * mu_r * r_eff * r_eff;
    Vec3 m = m_roll - dot(m_roll, n) * n;
    m = m - (k_r * dt) * w_roll;
    const double m_max = mu_r * r_eff * f_n_abs;
    const double m2 = dot(m, m);
    if (m2 > m_max * m_max) m = (m_max / std::sqrt(m2)) * m;
    m_roll = m;
    return m;
  }
};

}  // namespace dosekit::dem
