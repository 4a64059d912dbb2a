// The accepted domain of the steady-flow models (Kirya, kirya.hpp; Beverloo, beverloo.hpp), of
// the discrete layer approach (dla.hpp) and of the dosing time (dose_time.hpp):
// the operating envelope over which their error bounds against the paper's equations are shown
// for double, float and Fix64 (tests/flightlib/test_envelope.cpp: a dense random sweep of the
// whole box below plus its corners; docs/models.md, "Accepted domain"). An input outside it
// is refused with out_of_domain rather than evaluated without a bound: outside, Fix64's
// absolute resolution (2^-32) is no longer small against the results, and near D = k d
// Beverloo's (D - k d) cancels the inputs' rounding into the rate.
// Context: constants and pure functions, any thread, ISR-safe.
#pragma once

#include "dosekit/flight/scalar.hpp"
#include "dosekit/flight/units.hpp"

namespace dosekit::flight::domain {

// Both models.
inline constexpr double kGMin = 0.01 * kG0;   ///< gravity along the axis (m/s^2)
inline constexpr double kGMax = 4.0 * kG0;    ///< (m/s^2)
inline constexpr double kGrainMin = 1e-5;     ///< grain diameter d (m): 10 um
inline constexpr double kGrainMax = 3e-3;     ///< (m): 3 mm
inline constexpr double kOpeningMin = 2e-3;   ///< slit width a, orifice D (m): 2 mm
inline constexpr double kOpeningMax = 0.1;    ///< (m): 100 mm
inline constexpr double kBulkMin = 300.0;     ///< bulk density rho_b = rho (1 - porosity) (kg/m^3)
inline constexpr double kBulkMax = 10'000.0;  ///< (kg/m^3)
// Kirya (a >= kOpeningOverGrain d besides: a slit only a few grains wide is not the
// continuum the model describes, and its loss coefficient zeta grows as (kappa d / a)^2).
inline constexpr double kMuMin = 0.05;    ///< friction coefficient tan(phi) (-)
inline constexpr double kMuMax = 1.2;     ///< (-)
inline constexpr double kKappaMin = 1.0;  ///< kinetic coefficient kappa (-); paper: 10
inline constexpr double kKappaMax = 20.0;
inline constexpr double kK2Min = 0.5;  ///< outflow coefficient K2 (-); paper: ~1
inline constexpr double kK2Max = 2.0;
inline constexpr double kOpeningOverGrain = 3.0;  ///< a >= 3 d
inline constexpr double kLengthMin = 1e-3;        ///< orifice / slot length L (m): 1 mm
inline constexpr double kLengthMax = 0.1;         ///< (m): 100 mm
// Beverloo (D >= kOpeningOverKd k d besides).
inline constexpr double kCMin = 0.2;  ///< discharge coefficient C (-)
inline constexpr double kCMax = 1.5;
inline constexpr double kKMax = 3.0;           ///< empty-annulus coefficient k in [0, 3] (-)
inline constexpr double kOpeningOverKd = 2.0;  ///< D >= 2 k d: (D - k d) >= D / 2

// DLA (the slit a as kOpeningMin..kOpeningMax besides).
inline constexpr double kXiMin = 0.01;                   ///< layer start height xi (m)
inline constexpr double kXiMax = 1.0;                    ///< (m)
inline constexpr double kDlaQMin = 1e-4;                 ///< flow rate per metre of slit Q (m^2/s)
inline constexpr double kDlaQMax = 1e-2;                 ///< (m^2/s)
inline constexpr double kAlphaMin = 0.2617993877991494;  ///< throat angle alpha: pi/12 (rad)
inline constexpr double kAlphaMax = 2.0943951023931953;  ///< 2 pi/3 (rad)
inline constexpr double kLayerMin = 1e-4;                ///< layer thickness h (m): 0.1 mm
inline constexpr double kLayerMax = 1e-2;                ///< (m): 10 mm

// time_to_deliver (dose_time.hpp): g_ref as kGMin..kGMax and the profile's g in [0, kGMax]
// besides (a profile may pass through 0 g).
inline constexpr double kDoseRateMin = 1e-5;    ///< rate at g_ref (kg/s): 10 mg/s
inline constexpr double kDoseRateMax = 1.0;     ///< (kg/s)
inline constexpr double kDoseMassMin = 1e-5;    ///< mass to deliver (kg): 10 mg
inline constexpr double kDoseMassMax = 10.0;    ///< (kg)
inline constexpr double kDoseTimeAbsMax = 1e6;  ///< |t| of t_start and of the profile's points (s)

/// Lo <= x <= Hi, with the bounds converted to T as the caller's inputs are (at compile time:
/// two comparisons on the target).
template <double Lo, double Hi, Scalar T>
[[nodiscard]] constexpr bool within(T x) noexcept {
  constexpr T lo = from_double<T>(Lo);
  constexpr T hi = from_double<T>(Hi);
  return !(x < lo) && !(x > hi);
}

}  // namespace dosekit::flight::domain
