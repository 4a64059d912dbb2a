// The pull-off force of a contact law, and the cohesion strength that gives a wanted one.
// Pull-off: the largest tensile load a resting contact holds, max over the overlap d of
// F_coh(d) - F_el(d), F_el the normal model's elastic force (the dashpot does no work in a
// quasi-static pull). Beyond it no static state exists and the contact breaks.
//   vdW: F_coh is F(s_min) for every d >= 0 and F_el >= 0, so the pull-off is F(s_min) =
//        A_H R* / (6 s_min^2), for any stiffness.
//   SJKR: F_coh = k_c A(d) (cohesion.hpp) grows with d; the maximum, found numerically, depends
//        on the normal law (linear k_n d, Hertz 4/3 Y* sqrt(R*) d^{3/2}).
#pragma once

#include <cmath>

#include "dosekit/dem/engine/contact/contact_model.hpp"

namespace dosekit::dem {

/// F_el(d) of the law's normal model (N), no dashpot.
[[nodiscard]] inline double elastic_normal_force_n(const ContactModel& law, double overlap_m,
                                                   double r_eff) {
  if (law.hertz) {
    return 4.0 / 3.0 * law.hertz_model.young_eff * std::sqrt(r_eff) * std::pow(overlap_m, 1.5);
  }
  return law.linear.k_n * overlap_m;
}

/// R* of radii r_i and r_j (r_j = 0: a wall, R* = r_i).
[[nodiscard]] inline double effective_radius_m(double r_i, double r_j) {
  return r_j == 0.0 ? r_i : r_i * r_j / (r_i + r_j);
}

/// The pull-off force (N) of `law` between radii r_i and r_j (r_j = 0: a wall), and the
/// overlap where the net attraction peaks (m; 0 for vdW and for no cohesion).
struct PullOff {
  double force_n;
  double overlap_m;
};
[[nodiscard]] inline PullOff pull_off(const ContactModel& law, double r_i, double r_j) {
  const double r_eff = effective_radius_m(r_i, r_j);
  const Cohesion& c = law.cohesion;
  switch (c.law) {
    case CohesionLaw::none:
      return {0.0, 0.0};
    case CohesionLaw::vdw:
      return {c.force_n(0.0, r_i, r_j, r_eff), 0.0};
    case CohesionLaw::sjkr:
      break;
  }
  // SJKR: net(d) = k_c A(d) - F_el(d) is concave on 0 < d < min radius (A is a concave
  // polynomial there, F_el linear or convex): golden-section search for its maximum.
  auto net = [&](double d) {
    return c.force_n(d, r_i, r_j, r_eff) - elastic_normal_force_n(law, d, r_eff);
  };
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = 0.0, b = r_j == 0.0 ? r_i : (r_i < r_j ? r_i : r_j);
  double x1 = b - phi * (b - a), x2 = a + phi * (b - a);
  double f1 = net(x1), f2 = net(x2);
  for (int it = 0; it < 200 && b - a > 1e-15 * (r_i + r_j); ++it) {
    if (f1 < f2) {
      a = x1, x1 = x2, f1 = f2;
      x2 = a + phi * (b - a), f2 = net(x2);
    } else {
      b = x2, x2 = x1, f2 = f1;
      x1 = b - phi * (b - a), f1 = net(x1);
    }
  }
  const double d = 0.5 * (a + b);
  const double f = net(d);
  return f > 0.0 ? PullOff{f, d} : PullOff{0.0, 0.0};
}

/// Sets the strength of law.cohesion (k_c for SJKR, A_H for vdW; its other parameters as
/// given) so that pull_off(law, r_i, r_j).force_n = target_n (> 0). Returns false where the
/// law has no cohesion.
inline bool set_cohesion_for_pull_off(ContactModel& law, double r_i, double r_j, double target_n) {
  Cohesion& c = law.cohesion;
  if (c.law == CohesionLaw::vdw) {
    const double s = c.min_separation_m;
    c.hamaker_j = 6.0 * s * s * target_n / effective_radius_m(r_i, r_j);
    return true;
  }
  if (c.law != CohesionLaw::sjkr) return false;
  // The pull-off grows with k_c (net(d) does at every d): bracket, then bisect.
  double lo = 0.0, hi = 1.0;
  c.energy_density_j_m3 = hi;
  while (pull_off(law, r_i, r_j).force_n < target_n && hi < 1e300) {
    lo = hi, hi *= 2.0;
    c.energy_density_j_m3 = hi;
  }
  for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
    c.energy_density_j_m3 = 0.5 * (lo + hi);
    (pull_off(law, r_i, r_j).force_n < target_n ? lo : hi) = c.energy_density_j_m3;
  }
  c.energy_density_j_m3 = hi;
  return true;
}

}  // namespace dosekit::dem
