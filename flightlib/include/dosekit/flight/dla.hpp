// Discrete layer approach (seed paper eqs 1-7): motion of the thin layer that started at height
// xi in a 2D wedge hopper (slit a, throat angle alpha, alpha1 = alpha/2) emptying at a steady
// flow rate Q, and the emptying time of that layer.
// tan(alpha1) is computed once, at configuration (dla_configure), in T itself: float/double
// with std::tan, Fix64 with a bounded fixed-point Taylor series (scalar.hpp).
// Context: pure functions, any thread, reentrant, ISR-safe; no heap, no exceptions.
#pragma once

#include "dosekit/flight/domain.hpp"
#include "dosekit/flight/scalar.hpp"
#include "dosekit/flight/status.hpp"

namespace dosekit::flight {

template <Scalar T>
struct DlaParams {
  T xi_m = from_double<T>(0.3);      ///< initial height of the layer centre above the slit (m)
  T Q_m2_s = from_double<T>(0.003);  ///< steady flow rate per metre of slit (m^2/s)
  T a_m = from_double<T>(0.1);       ///< slit width (m)
  T alpha_rad = from_double<T>(1.0471975511965976);  ///< throat angle alpha in (0, pi) (rad)
  T h_m = from_double<T>(0.001);                     ///< layer thickness h (m)
};

/// Configuration-time constants, lengths normalised by the slit width a so that the near-exit
/// differences of eqs 5-6 keep their resolution in fixed point: A/a, B/a with
/// A = xi tan(alpha1) + a/2, B = (h/2) tan(alpha1), and Q tan(alpha1) / a^2.
template <Scalar T>
struct DlaConfig {
  T xi_m, Q_m2_s, a_m, h_m;
  T tan_a1;    ///< tan(alpha/2) (-)
  T A_n, B_n;  ///< A/a, B/a (-)
  T q_n_1_s;   ///< Q tan(alpha1) / a^2 (1/s)
};

template <Scalar T>
struct DlaState {
  T y_m;    ///< Euler position of the layer centre above the slit, eq 3 (m)
  T v_m_s;  ///< its velocity dy/dt, eq 7 (m/s, negative: downwards)
  T h1_m;   ///< layer thickness, eq 4 (m)
};

/// Which bound of the accepted domain (domain.hpp) `p` violates first, as a fixed text for
/// messages; nullptr when inside.
template <Scalar T>
[[nodiscard]] constexpr const char* dla_domain_violation(const DlaParams<T>& p) noexcept {
  using namespace domain;
  if (!within<kXiMin, kXiMax>(p.xi_m)) return "xi outside [0.01, 1] m";
  if (!within<kDlaQMin, kDlaQMax>(p.Q_m2_s)) return "Q outside [1e-4, 1e-2] m^2/s";
  if (!within<kOpeningMin, kOpeningMax>(p.a_m)) return "a outside [2, 100] mm";
  if (!within<kAlphaMin, kAlphaMax>(p.alpha_rad)) return "alpha outside [pi/12, 2 pi/3] rad";
  if (!within<kLayerMin, kLayerMax>(p.h_m)) return "h outside [0.1, 10] mm";
  return nullptr;
}

/// Validates and precomputes. invalid_parameter: NaN/inf/<= 0; out_of_domain: outside the
/// accepted domain (domain.hpp), or the layer's lower face starts below the wedge apex (A <= B).
template <Scalar T>
[[nodiscard]] Result<DlaConfig<T>> dla_configure(const DlaParams<T>& p) noexcept {
  if (!is_positive(p.xi_m) || !is_positive(p.Q_m2_s) || !is_positive(p.a_m) ||
      !is_positive(p.alpha_rad) || !is_positive(p.h_m)) {
    return fail(Status::invalid_parameter);
  }
  if (dla_domain_violation(p) != nullptr) return fail(Status::out_of_domain);
  const T half = from_double<T>(0.5);
  if (!(p.alpha_rad < from_double<T>(3.141592653589793))) return fail(Status::out_of_domain);
  DlaConfig<T> c{};
  c.xi_m = p.xi_m;
  c.Q_m2_s = p.Q_m2_s;
  c.a_m = p.a_m;
  c.h_m = p.h_m;
  c.tan_a1 = tan(p.alpha_rad * half);
  if (!is_positive(c.tan_a1)) return fail(Status::out_of_domain);
  c.A_n = p.xi_m * c.tan_a1 / p.a_m + half;
  c.B_n = p.h_m * half * c.tan_a1 / p.a_m;
  c.q_n_1_s = (p.Q_m2_s / p.a_m) * (c.tan_a1 / p.a_m);
  if (!is_finite(c.A_n) || !is_finite(c.B_n) || !is_finite(c.q_n_1_s))
    return fail(Status::overflow);
  if (!(c.A_n > c.B_n)) return fail(Status::out_of_domain);
  return c;
}

/// Layer state at t_s = t - t0 >= 0, in forms algebraically identical to eqs 3-7 without their
/// cancellations (h11 - h12 = 4AB/(h11 + h12)), evaluated with lengths in units of a:
///   h1 = 2 A h / (h11 + h12),  y = ((h11 + h12)/2 - a/2) / tan(alpha1),
///   v = -(Q/4) (1/h11 + 1/h12).
/// layer_exited: the roots of eqs 5-6 are no longer real, or y < 0 (the layer has left).
template <Scalar T>
[[nodiscard]] Result<DlaState<T>> dla_state(const DlaConfig<T>& c, T t_s) noexcept {
  const T zero = from_double<T>(0.0);
  const T one = from_double<T>(1.0);
  if (!is_finite(t_s) || t_s < zero) return fail(Status::invalid_parameter);
  const T tau = t_s * c.q_n_1_s;  // (t - t0) Q tan(alpha1) / a^2 (-)
  const T upper = c.A_n + c.B_n;
  const T lower = c.A_n - c.B_n;
  const T r12 = lower * lower - tau;
  if (!is_finite(tau) || !is_finite(r12)) return fail(Status::overflow);
  if (!(r12 > zero)) return fail(Status::layer_exited);
  const T h11 = sqrt(upper * upper - tau);  // eq 5, / a
  const T h12 = sqrt(r12);                  // eq 6, / a
  const T sum = h11 + h12;
  if (sum < one) return fail(Status::layer_exited);  // y < 0
  const T half = from_double<T>(0.5);
  DlaState<T> s{};
  s.y_m = (sum - one) * half * (c.a_m / c.tan_a1);
  s.h1_m = (from_double<T>(2.0) * c.A_n) * c.h_m / sum;
  s.v_m_s = -(c.Q_m2_s / c.a_m * from_double<T>(0.25)) * (one / h11 + one / h12);
  if (!is_finite(s.y_m) || !is_finite(s.h1_m) || !is_finite(s.v_m_s)) return fail(Status::overflow);
  return s;
}

/// Time for the layer that started at xi to reach the slit (y = 0), solved exactly from eq 3
/// (equivalently, area conservation):
///   T_empty = xi (xi tan(alpha1) + a) (1 - (h tan(alpha1)/a)^2) / Q.
/// out_of_domain when the layer cannot reach y = 0 with real roots (4 A B >= a^2, which also
/// covers h tan(alpha1) >= a).
template <Scalar T>
[[nodiscard]] Result<T> dla_empty_time(const DlaConfig<T>& c) noexcept {
  const T one = from_double<T>(1.0);
  const T r = c.h_m * c.tan_a1 / c.a_m;
  // 4AB < a^2  <=>  4 (A/a) (B/a) < 1
  const T fit = from_double<T>(4.0) * c.A_n * c.B_n;
  if (!is_finite(fit)) return fail(Status::overflow);
  if (!(fit < one)) return fail(Status::out_of_domain);
  const T t = c.xi_m * ((c.xi_m * c.tan_a1 + c.a_m) / c.Q_m2_s) * (one - r * r);
  if (!is_finite(t)) return fail(Status::overflow);
  return t;
}

#define DOSEKIT_DLA_EXTERN(T)                                                          \
  extern template Result<DlaConfig<T>> dla_configure<T>(const DlaParams<T>&) noexcept; \
  extern template Result<DlaState<T>> dla_state<T>(const DlaConfig<T>&, T) noexcept;   \
  extern template Result<T> dla_empty_time<T>(const DlaConfig<T>&) noexcept;
DOSEKIT_DLA_EXTERN(float)
DOSEKIT_DLA_EXTERN(double)
DOSEKIT_DLA_EXTERN(Fix64)
#undef DOSEKIT_DLA_EXTERN

}  // namespace dosekit::flight
