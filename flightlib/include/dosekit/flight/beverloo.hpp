// Beverloo's correlation (Beverloo et al. 1961, cited by the seed paper) for the mass discharge
// rate of grains through an orifice: 3D circular, square, and 2D slot forms, C and k as inputs.
// Context: pure functions, any thread, reentrant, ISR-safe; no heap, no exceptions.
#pragma once

#include <cstdint>

#include "dosekit/flight/domain.hpp"
#include "dosekit/flight/material.hpp"
#include "dosekit/flight/scalar.hpp"
#include "dosekit/flight/status.hpp"
#include "dosekit/flight/units.hpp"

namespace dosekit::flight {

enum class OrificeShape : std::uint8_t {
  circle,  ///< W = C rho_b sqrt(g) (D - k d)^{5/2}
  square,  ///< side D: the circle form times 4/pi (area ratio of square to inscribed circle)
  slot,    ///< 2D slot of width D, length L: W = C rho_b sqrt(g) L (D - k d)^{3/2}
};

template <Scalar T>
struct BeverlooParams {
  T g_m_s2 = from_double<T>(kG0);  ///< gravity (m/s^2)
  T D_m = from_double<T>(0.01);    ///< orifice diameter / side / slot width (m)
  T d_m = from_double<T>(0.001);   ///< grain diameter (m)
  T C = from_double<T>(0.58);      ///< discharge coefficient (-), > 0
  T k = from_double<T>(1.5);       ///< empty-annulus coefficient (-), >= 0 (0 is allowed)
  OrificeShape shape = OrificeShape::circle;
  T length_m = from_double<T>(0.0);  ///< slot length L (m); used, and must be > 0, for slot only
};

/// Which bound of the accepted domain (domain.hpp) `p` with bulk density `rho_b` violates
/// first, as a fixed text for messages; nullptr when inside.
template <Scalar T>
[[nodiscard]] constexpr const char* beverloo_domain_violation(const BeverlooParams<T>& p,
                                                              T rho_b) noexcept {
  using namespace domain;
  if (!within<kGMin, kGMax>(p.g_m_s2)) return "g outside [0.01, 4] g0 (0.0980665-39.2266 m/s^2)";
  if (!within<kOpeningMin, kOpeningMax>(p.D_m)) return "D outside [2, 100] mm";
  if (!within<kGrainMin, kGrainMax>(p.d_m)) return "d outside [10 um, 3 mm]";
  if (!within<kCMin, kCMax>(p.C)) return "C outside [0.2, 1.5]";
  if (!within<0.0, kKMax>(p.k)) return "k outside [0, 3]";
  static_assert(kOpeningOverKd == 2.0, "the check below doubles k d by a sum");
  const T kd = p.k * p.d_m;
  if (p.D_m < kd + kd) return "D below 2 k d";
  if (!within<kBulkMin, kBulkMax>(rho_b)) return "bulk density outside [300, 10000] kg/m^3";
  if (p.shape == OrificeShape::slot && !within<kLengthMin, kLengthMax>(p.length_m)) {
    return "slot length outside [1, 100] mm";
  }
  return nullptr;
}

/// Mass discharge rate (kg/s). (D-kd)^{5/2} is formed as ((rho_b x) x) sqrt(g x), x = D - k d,
/// so no small length is raised to a power. invalid_parameter: NaN/inf/<= 0 inputs (k < 0,
/// slot without length); out_of_domain: D < 2 k d (near D = k d the difference cancels the
/// inputs' rounding), or an input outside the accepted domain (domain.hpp); overflow: Fix64
/// range.
template <Scalar T>
[[nodiscard]] Result<T> beverloo_mass_rate(const BeverlooParams<T>& p,
                                           const Material<T>& m) noexcept {
  const T zero = from_double<T>(0.0);
  if (!is_positive(p.g_m_s2) || !is_positive(p.D_m) || !is_positive(p.d_m) || !is_positive(p.C) ||
      !is_finite(p.k) || p.k < zero) {
    return fail(Status::invalid_parameter);
  }
  if (p.shape == OrificeShape::slot && !is_positive(p.length_m))
    return fail(Status::invalid_parameter);
  const Result<T> rho_b = bulk_density(m);
  if (!rho_b) return fail(rho_b.error());
  if (beverloo_domain_violation(p, *rho_b) != nullptr) return fail(Status::out_of_domain);
  const T x = p.D_m - p.k * p.d_m;
  if (!(x > zero)) return fail(Status::out_of_domain);
  const T root = sqrt(p.g_m_s2 * x);  // sqrt(g) sqrt(x)
  T w{};
  switch (p.shape) {
    case OrificeShape::circle:
      w = p.C * (((*rho_b * x) * x) * root);
      break;
    case OrificeShape::square:
      w = (from_double<T>(4.0 / 3.14159265358979323846) * p.C) * (((*rho_b * x) * x) * root);
      break;
    case OrificeShape::slot:
      w = p.C * (((*rho_b * p.length_m) * x) * root);
      break;
    default:
      return fail(Status::invalid_parameter);
  }
  if (!is_finite(w)) return fail(Status::overflow);
  return w;
}

extern template Result<float> beverloo_mass_rate<float>(const BeverlooParams<float>&,
                                                        const Material<float>&) noexcept;
extern template Result<double> beverloo_mass_rate<double>(const BeverlooParams<double>&,
                                                          const Material<double>&) noexcept;
extern template Result<Fix64> beverloo_mass_rate<Fix64>(const BeverlooParams<Fix64>&,
                                                        const Material<Fix64>&) noexcept;

}  // namespace dosekit::flight
