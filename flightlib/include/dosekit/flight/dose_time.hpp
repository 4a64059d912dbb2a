// Dosing time under a gravity profile: when will a requested mass be delivered, given g(t)?
// Rate models of the sqrt(g) law (Kirya and Beverloo: rate = r_ref sqrt(g / g_ref)) are
// integrated exactly per linear segment of the profile; the crossing time is found by Newton's
// method safeguarded by bisection (<= 64 iterations).
// Context: pure functions, any thread, reentrant, ISR-safe; no heap, no exceptions.
#pragma once

#include "dosekit/flight/beverloo.hpp"
#include "dosekit/flight/domain.hpp"
#include "dosekit/flight/gravity_profile.hpp"
#include "dosekit/flight/kirya.hpp"
#include "dosekit/flight/scalar.hpp"
#include "dosekit/flight/status.hpp"

namespace dosekit::flight {

/// rate(g) = rate_ref_kg_s * sqrt(g / g_ref_m_s2) (kg/s).
template <Scalar T>
struct SqrtGravityRate {
  T rate_ref_kg_s;  ///< mass rate at g_ref (kg/s), > 0
  T g_ref_m_s2;     ///< reference gravity (m/s^2), > 0
};

/// Kirya rate model of a rectangular orifice a x L at g_ref = p.g_m_s2.
template <Scalar T>
[[nodiscard]] Result<SqrtGravityRate<T>> kirya_rate_model(const KiryaParams<T>& p, T length_m,
                                                          const Material<T>& m) noexcept {
  const Result<OrificeRate<T>> r = kirya_orifice_rate(p, length_m, m);
  if (!r) return fail(r.error());
  return SqrtGravityRate<T>{r->mass_rate_kg_s, p.g_m_s2};
}

/// Beverloo rate model at g_ref = p.g_m_s2.
template <Scalar T>
[[nodiscard]] Result<SqrtGravityRate<T>> beverloo_rate_model(const BeverlooParams<T>& p,
                                                             const Material<T>& m) noexcept {
  const Result<T> w = beverloo_mass_rate(p, m);
  if (!w) return fail(w.error());
  return SqrtGravityRate<T>{*w, p.g_m_s2};
}

namespace detail {
/// Mass delivered over a duration tau during which g goes linearly from g0 to g1, per unit of
/// c = rate_ref / sqrt(g_ref): integral of sqrt(g) dt = (2/3) tau (g1^{3/2} - g0^{3/2})/(g1 - g0)
/// in the identity form (2/3) tau (g0 + sqrt(g0 g1) + g1) / (sqrt g0 + sqrt g1) (no 0/0 when
/// g1 = g0, exact for a constant g).
template <Scalar T>
[[nodiscard]] T sqrt_g_integral(T g0, T g1, T tau) noexcept {
  const T s0 = sqrt(g0);
  const T s1 = sqrt(g1);
  const T den = s0 + s1;
  if (!(den > from_double<T>(0.0))) return from_double<T>(0.0);
  return from_double<T>(2.0 / 3.0) * tau * ((g0 + s0 * s1 + g1) / den);
}

template <Scalar T>
[[nodiscard]] constexpr T solve_tolerance() noexcept {
  if constexpr (std::is_same_v<T, Fix64>) {
    return Fix64::from_raw(2);
  } else if constexpr (std::is_same_v<T, float>) {
    return 2.5e-7f;
  } else {
    return 5e-16;
  }
}

/// Smallest tau in [0, len] with c * integral(0..tau) sqrt(g0 + slope t) dt = target, where the
/// integral over the whole segment reaches target. Newton, bisection safeguard, <= 64 steps.
template <Scalar T>
[[nodiscard]] Result<T> solve_in_segment(T c, T g0, T slope, T len, T target) noexcept {
  const T zero = from_double<T>(0.0);
  T lo = zero;
  T hi = len;
  const T rate0 = c * sqrt(g0);
  T tau = rate0 > zero ? min(target / rate0, len) : len * from_double<T>(0.5);
  for (int it = 0; it < 64; ++it) {
    // Relative to the answer (the iterate), not to the segment: a dose that ends early in a long
    // segment is solved to the same relative precision as one that fills it.
    const T tol = solve_tolerance<T>() * max(tau, from_double<T>(1.0));
    const T g_tau = max(g0 + slope * tau, zero);
    const T f = c * sqrt_g_integral(g0, g_tau, tau) - target;
    if (f < zero) {
      lo = tau;
    } else {
      hi = tau;
    }
    const T df = c * sqrt(g_tau);
    T next = df > zero ? tau - f / df : lo;
    if (!(df > zero) || !is_finite(next) || !(next > lo) || !(next < hi)) {
      next = lo + (hi - lo) * from_double<T>(0.5);
    }
    if (abs(next - tau) <= tol || !((hi - lo) > tol)) return next;
    tau = next;
  }
  return fail(Status::not_converged);
}
}  // namespace detail

/// The first input of time_to_deliver outside its accepted domain (domain.hpp), or nullptr.
/// One pass over the profile's points (bounded by its capacity).
template <Scalar T>
[[nodiscard]] constexpr const char* dose_time_domain_violation(const GravityProfileView<T>& profile,
                                                               const SqrtGravityRate<T>& rate,
                                                               T mass_kg, T t_start_s) noexcept {
  using namespace domain;
  if (!within<kDoseRateMin, kDoseRateMax>(rate.rate_ref_kg_s))
    return "rate outside [1e-5, 1] kg/s at g_ref";
  if (!within<kGMin, kGMax>(rate.g_ref_m_s2))
    return "g_ref outside [0.01, 4] g0 (0.0980665-39.2266 m/s^2)";
  if (!within<kDoseMassMin, kDoseMassMax>(mass_kg)) return "mass outside [1e-5, 10] kg";
  if (!within<-kDoseTimeAbsMax, kDoseTimeAbsMax>(t_start_s)) return "t_start outside +-1e6 s";
  for (std::size_t k = 0; k < profile.t_s.size(); ++k) {
    if (!within<-kDoseTimeAbsMax, kDoseTimeAbsMax>(profile.t_s[k]))
      return "a profile time outside +-1e6 s";
    if (!within<0.0, kGMax>(profile.g_m_s2[k]))
      return "a profile g outside [0, 4] g0 (0-39.2266 m/s^2)";
  }
  return nullptr;
}

/// Absolute time (s) at which `mass_kg` has been delivered, flowing from t_start_s under the
/// profile. invalid_parameter: invalid profile/rate/mass; out_of_domain: an input outside the
/// accepted domain (dose_time_domain_violation), or the mass is never reached (g stays 0 after
/// the profile ends); not_converged: the bounded solve failed; overflow: Fix64 range.
template <Scalar T>
[[nodiscard]] Result<T> time_to_deliver(const GravityProfileView<T>& profile,
                                        const SqrtGravityRate<T>& rate, T mass_kg,
                                        T t_start_s) noexcept {
  if (validate_profile(profile) != Status::ok || !is_positive(rate.rate_ref_kg_s) ||
      !is_positive(rate.g_ref_m_s2) || !is_positive(mass_kg) || !is_finite(t_start_s)) {
    return fail(Status::invalid_parameter);
  }
  if (dose_time_domain_violation(profile, rate, mass_kg, t_start_s) != nullptr)
    return fail(Status::out_of_domain);
  const T zero = from_double<T>(0.0);
  const T c = rate.rate_ref_kg_s / sqrt(rate.g_ref_m_s2);
  const std::size_t n = profile.t_s.size();
  T cursor = t_start_s;
  T remaining = mass_kg;
  // Segment k = 0: constant g[0] before t[0]; k = 1..n-1: linear between points k-1 and k.
  for (std::size_t k = 0; k < n; ++k) {
    const T t_end = profile.t_s[k];
    if (!(cursor < t_end)) continue;
    const T g0 = profile_g_at(profile, cursor);
    const T g1 = k == 0 ? g0 : profile.g_m_s2[k];
    const T len = t_end - cursor;
    const T delivered = c * detail::sqrt_g_integral(g0, g1, len);
    if (!is_finite(delivered)) return fail(Status::overflow);
    if (delivered >= remaining) {
      const T slope = (g1 - g0) / len;
      const Result<T> tau = detail::solve_in_segment(c, g0, slope, len, remaining);
      if (!tau) return fail(tau.error());
      return cursor + *tau;
    }
    remaining = remaining - delivered;
    cursor = t_end;
  }
  // After the last point: constant g.
  const T g_last = profile_g_at(profile, cursor);
  if (!(g_last > zero)) return fail(Status::out_of_domain);
  const T t = cursor + remaining / (c * sqrt(g_last));
  if (!is_finite(t)) return fail(Status::overflow);
  return t;
}

#define DOSEKIT_DOSE_EXTERN(T)                                                                    \
  extern template Result<SqrtGravityRate<T>> kirya_rate_model<T>(const KiryaParams<T>&, T,        \
                                                                 const Material<T>&) noexcept;    \
  extern template Result<SqrtGravityRate<T>> beverloo_rate_model<T>(const BeverlooParams<T>&,     \
                                                                    const Material<T>&) noexcept; \
  extern template Result<T> time_to_deliver<T>(const GravityProfileView<T>&,                      \
                                               const SqrtGravityRate<T>&, T, T) noexcept;
DOSEKIT_DOSE_EXTERN(float)
DOSEKIT_DOSE_EXTERN(double)
DOSEKIT_DOSE_EXTERN(Fix64)
#undef DOSEKIT_DOSE_EXTERN

}  // namespace dosekit::flight
