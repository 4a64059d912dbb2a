// Generic scalar math used by every flightlib model, for T = float, double and Fix64:
// from_double<T>() / to_double(), sqrt, is_finite, abs, min/max, and tan (DLA's tan(alpha/2),
// evaluated once at configuration time; for Fix64 by a bounded Taylor series in fixed point).
// float/double use <cmath> (IEEE sqrt is correctly rounded; never -ffast-math).
// Context: pure functions, any thread, reentrant, ISR-safe.
#pragma once

#include <cmath>
#include <type_traits>

#include "dosekit/flight/fixed_point.hpp"

namespace dosekit::flight {

template <class T>
concept Scalar = std::is_same_v<T, float> || std::is_same_v<T, double> || std::is_same_v<T, Fix64>;

/// Converts a configuration constant or a test input to T (Fix64: nearest, NaR when not finite
/// or out of range). constexpr, so constants in model code fold at compile time.
template <Scalar T>
[[nodiscard]] constexpr T from_double(double x) noexcept {
  if constexpr (std::is_same_v<T, Fix64>) {
    return Fix64::from_double(x);
  } else {
    return static_cast<T>(x);
  }
}

[[nodiscard]] constexpr double to_double(double x) noexcept {
  return x;
}
[[nodiscard]] constexpr double to_double(float x) noexcept {
  return static_cast<double>(x);
}
[[nodiscard]] constexpr double to_double(Fix64 x) noexcept {
  return x.to_double();
}

[[nodiscard]] inline bool is_finite(double x) noexcept {
  return std::isfinite(x);
}
[[nodiscard]] inline bool is_finite(float x) noexcept {
  return std::isfinite(x);
}

[[nodiscard]] inline double sqrt(double x) noexcept {
  return std::sqrt(x);
}
[[nodiscard]] inline float sqrt(float x) noexcept {
  return std::sqrt(x);
}

[[nodiscard]] inline double abs(double x) noexcept {
  return std::fabs(x);
}
[[nodiscard]] inline float abs(float x) noexcept {
  return std::fabs(x);
}

template <Scalar T>
[[nodiscard]] constexpr T min(T a, T b) noexcept {
  return b < a ? b : a;
}
template <Scalar T>
[[nodiscard]] constexpr T max(T a, T b) noexcept {
  return a < b ? b : a;
}

/// True when x is finite and > 0 (the "valid positive input" test of every model).
template <Scalar T>
[[nodiscard]] inline bool is_positive(T x) noexcept {
  return is_finite(x) && x > from_double<T>(0.0);
}

namespace detail {
/// sin and cos of x (|x| <= pi/2) by their Taylor series to x^25 / x^24 in nested form
/// (s = 1 - x^2/((2k)(2k+1)) s, from k = 12 down): 12 bounded steps, truncation < 1e-17.
constexpr void fix64_sin_cos(Fix64 x, Fix64& s, Fix64& c) noexcept {
  const Fix64 x2 = x * x;
  Fix64 sn(1);
  Fix64 cn(1);
  for (int k = 12; k >= 1; --k) {
    sn = Fix64(1) - x2 * sn / Fix64((2 * k) * (2 * k + 1));
    cn = Fix64(1) - x2 * cn / Fix64((2 * k - 1) * (2 * k));
  }
  s = x * sn;
  c = cn;
}
}  // namespace detail

/// tan(x) for |x| < pi/2; outside (or for NaN) NaN / NaR. Used at configuration time only.
[[nodiscard]] inline double tan(double x) noexcept {
  return std::fabs(x) < 1.5707963267948966 ? std::tan(x) : __builtin_nan("");
}
[[nodiscard]] inline float tan(float x) noexcept {
  return std::fabs(x) < 1.57079632679f ? std::tan(x) : __builtin_nanf("");
}
[[nodiscard]] constexpr Fix64 tan(Fix64 x) noexcept {
  const Fix64 half_pi = Fix64::from_double(1.5707963267948966);
  if (x.is_nar() || !(abs(x) < half_pi)) return Fix64::nar();
  Fix64 s;
  Fix64 c;
  detail::fix64_sin_cos(x, s, c);
  if (c <= Fix64(0)) return Fix64::nar();  // within a few LSB of pi/2
  return s / c;
}

}  // namespace dosekit::flight
