// Bulk material of a granular sample: grain density and porosity give the bulk density that
// turns volume rates (Kirya, Q*L) into mass rates, and that Beverloo uses directly.
// Context: pure functions, any thread, reentrant, ISR-safe.
#pragma once

#include "dosekit/flight/scalar.hpp"
#include "dosekit/flight/status.hpp"

namespace dosekit::flight {

template <Scalar T>
struct Material {
  T density_kg_m3 = from_double<T>(2900.0);  ///< grain (solid) density (kg/m^3); Table 1 sandstone
  T porosity = from_double<T>(0.36);         ///< void fraction in [0, 1) (-); Table 1
};

/// rho_b = rho_grain * (1 - porosity) (kg/m^3). density must be > 0, porosity in [0, 1).
template <Scalar T>
[[nodiscard]] Result<T> bulk_density(const Material<T>& m) noexcept {
  const T zero = from_double<T>(0.0);
  const T one = from_double<T>(1.0);
  if (!is_positive(m.density_kg_m3) || !is_finite(m.porosity) || m.porosity < zero ||
      !(m.porosity < one)) {
    return fail(Status::invalid_parameter);
  }
  const T rho_b = m.density_kg_m3 * (one - m.porosity);
  if (!is_finite(rho_b)) return fail(Status::overflow);
  return rho_b;
}

extern template Result<float> bulk_density<float>(const Material<float>&) noexcept;
extern template Result<double> bulk_density<double>(const Material<double>&) noexcept;
extern template Result<Fix64> bulk_density<Fix64>(const Material<Fix64>&) noexcept;

}  // namespace dosekit::flight
