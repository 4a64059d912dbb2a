// The contact law of a pair (grain-grain or grain-wall), composed of the small sub-models:
// normal (linear or Hertz), tangential spring with history, rolling resistance, cohesion
// (cohesion.hpp). One evaluator, written once, used by both the pair loop and the wall loop.
#pragma once

#include "dosekit/dem/engine/contact/cohesion.hpp"
#include "dosekit/dem/engine/contact/normal_hertz.hpp"
#include "dosekit/dem/engine/contact/normal_linear.hpp"
#include "dosekit/dem/engine/contact/rolling_epsd.hpp"
#include "dosekit/dem/engine/contact/tangential_history.hpp"
#include "dosekit/dem/engine/vec3.hpp"

namespace dosekit::dem {

/// Per-contact state that survives between steps (and neighbour-list rebuilds).
struct ContactHistory {
  Vec3 xi;      ///< tangential spring (m)
  Vec3 m_roll;  ///< rolling torque on grain i (N m)
};

struct ContactOut {
  Vec3 f;    ///< force on grain i (N); grain j gets -f
  Vec3 t_i;  ///< torque on grain i (N m)
  Vec3 t_j;  ///< torque on grain j (N m)
};

struct ContactModel {
  bool hertz = false;
  NormalLinear linear;
  NormalHertz hertz_model;
  TangentialHistory tangential;
  RollingEpsd rolling;
  Cohesion cohesion;

  /// n: unit normal from j to i; overlap > 0, or > -cohesion.range_m() (a gap within the
  /// cohesion law's range: then only the cohesive force, and the contact's history is reset);
  /// r_i, r_j radii (r_j = 0 for a wall); r_eff = R* (used by Hertz, rolling and cohesion);
  /// v_rel = v_i - v_j; w_i, w_j angular velocities (w_j = 0 for a wall).
  // Inlined into the pair and wall loops (called once per contact per step).
  [[nodiscard, gnu::always_inline]] inline ContactOut eval(Vec3 n, double overlap, double r_i,
                                                           double r_j, double m_eff, double r_eff,
                                                           Vec3 v_rel, Vec3 w_i, Vec3 w_j,
                                                           double dt, ContactHistory& h) const {
    if (cohesion.law == CohesionLaw::vdw && overlap <= 0.0) {  // apart, within the range
      h = ContactHistory{};
      ContactOut apart;
      apart.f = (-cohesion.force_n(overlap, r_i, r_j, r_eff)) * n;
      return apart;
    }
    const double v_n = dot(v_rel, n);
    double f_n = 0.0, k_t = 0.0, gamma_t = 0.0, k_roll = 0.0;
    if (hertz) {
      const auto o = hertz_model.eval(overlap, v_n, m_eff, r_eff);
      f_n = o.f_n;
      k_t = o.k_t;
      gamma_t = o.gamma_t;
      k_roll = 2.0 * hertz_model.young_eff * std::sqrt(r_eff * overlap);
    } else {
      const auto o = linear.eval(overlap, v_n, m_eff, r_eff);
      f_n = o.f_n;
      k_t = o.k_t;
      gamma_t = o.gamma_t;
      k_roll = linear.k_n;
    }
    const double f_abs = f_n < 0.0 ? -f_n : f_n;
    // Slip velocity of the contact point (i relative to j) and its tangential part.
    const Vec3 v_c = v_rel - cross(r_i * w_i + r_j * w_j, n);
    const Vec3 v_t = v_c - dot(v_c, n) * n;
    const Vec3 f_t = tangential.eval(h.xi, n, v_t, f_abs, k_t, gamma_t, dt);
    const Vec3 nxf = cross(n, f_t);
    ContactOut out;
    // The Coulomb limit above and the rolling limit below take the normal model's force
    // (cohesion.hpp: LIGGGHTS' default); the attraction only adds to the force.
    const double f_coh =
        cohesion.law == CohesionLaw::none ? 0.0 : cohesion.force_n(overlap, r_i, r_j, r_eff);
    out.f = (f_n - f_coh) * n + f_t;
    out.t_i = (-r_i) * nxf;
    out.t_j = (-r_j) * nxf;
    if (rolling.mu_r > 0.0) {
      const Vec3 m = rolling.eval(h.m_roll, n, w_i - w_j, f_abs, k_roll, r_eff, dt);
      out.t_i = out.t_i + m;
      out.t_j = out.t_j - m;
    }
    return out;
  }
};

}  // namespace dosekit::dem
