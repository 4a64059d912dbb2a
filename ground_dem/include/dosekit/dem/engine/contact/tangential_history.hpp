// Tangential spring with history and Coulomb limit (Cundall-Strack), as LAMMPS
// gran/hooke/history: the spring xi is kept in the tangent plane (rotated with the contact,
// magnitude preserved), F_t = -k_t xi - gamma_t v_t, and when |F_t| > mu |F_n| the force is
// scaled to the cone and the spring reset so that it is consistent with the sliding force.
#pragma once

#include "dosekit/dem/engine/vec3.hpp"

namespace dosekit::dem {

struct TangentialHistory {
  double mu = 0.6;

  /// `xi` is the stored spring (m), updated in place; `v_t` the tangential slip velocity.
  [[nodiscard]] Vec3 eval(Vec3& xi, Vec3 n, Vec3 v_t, double f_n_abs, double k_t, double gamma_t,
                          double dt) const {
    const double xi2 = dot(xi, xi);
    if (xi2 > 0.0) {  // project the old spring on the current tangent plane, keep its length
      Vec3 p = xi - dot(xi, n) * n;
      const double p2 = dot(p, p);
      xi = p2 > 0.0 ? std::sqrt(xi2 / p2) * p : Vec3{};
    }
    xi = xi + dt * v_t;
    Vec3 f = -(k_t * xi) - gamma_t * v_t;
    const double f2 = dot(f, f);
    const double f_max = mu * f_n_abs;
    if (f2 > f_max * f_max) {
      const double s = f_max / std::sqrt(f2);
      f = s * f;
      xi = (-1.0 / k_t) * (f + gamma_t * v_t);
    }
    return f;
  }
};

}  // namespace dosekit::dem
