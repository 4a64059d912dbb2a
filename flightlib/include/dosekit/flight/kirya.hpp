// Kirya's structural continuum model of the exit zone (seed paper eqs 8-22): the flow rate of
// grains per unit slit length out of a hopper slit of width a, its exit velocity profile, and
// the 3D rectangular-orifice volume and mass rates.
// Context: pure functions, any thread, reentrant, ISR-safe; no heap, no exceptions.
#pragma once

#include "dosekit/flight/domain.hpp"
#include "dosekit/flight/material.hpp"
#include "dosekit/flight/scalar.hpp"
#include "dosekit/flight/status.hpp"
#include "dosekit/flight/units.hpp"

namespace dosekit::flight {

template <Scalar T>
struct KiryaParams {
  T g_m_s2 = from_double<T>(kG0);  ///< gravity along the hopper axis (m/s^2)
  T mu = from_double<T>(0.6);      ///< inter-particle friction coefficient tan(phi) (-)
  T a_m = from_double<T>(0.01);    ///< slit (opening) width (m)
  T d_m = from_double<T>(0.001);   ///< grain diameter (m), must be < a
  T kappa = from_double<T>(10.0);  ///< kinetic coefficient kappa (-), paper: 10
  T k2 = from_double<T>(1.0);      ///< outflow coefficient K2 (-), paper: ~1
};

template <Scalar T>
struct KiryaFlow {
  T K1;      ///< eq 19 (-)
  T chi;     ///< chi', eq 20 (-)
  T zeta;    ///< loss coefficient, eq 22 (-)
  T h_c_m;   ///< parabola height h_c = K1 a / 2 (m)
  T Q_m2_s;  ///< volume flow rate per metre of slit, eq 18 (m^2/s)
};

template <Scalar T>
struct OrificeRate {
  T volume_rate_m3_s;  ///< Q * L (m^3/s)
  T mass_rate_kg_s;    ///< rho_b * Q * L (kg/s)
};

/// Which bound of the accepted domain (domain.hpp) `p` violates first, as a fixed text for
/// messages ("mu outside [0.05, 1.2]"); nullptr when `p` is inside.
template <Scalar T>
[[nodiscard]] constexpr const char* kirya_domain_violation(const KiryaParams<T>& p) noexcept {
  using namespace domain;
  if (!within<kGMin, kGMax>(p.g_m_s2)) return "g outside [0.01, 4] g0 (0.0980665-39.2266 m/s^2)";
  if (!within<kMuMin, kMuMax>(p.mu)) return "mu outside [0.05, 1.2]";
  if (!within<kOpeningMin, kOpeningMax>(p.a_m)) return "a outside [2, 100] mm";
  if (!within<kGrainMin, kGrainMax>(p.d_m)) return "d outside [10 um, 3 mm]";
  static_assert(kOpeningOverGrain == 3.0, "the check below adds d three times");
  if (p.a_m < p.d_m + p.d_m + p.d_m) return "a below 3 d";  // sums: no Fix64 product
  if (!within<kKappaMin, kKappaMax>(p.kappa)) return "kappa outside [1, 20]";
  if (!within<kK2Min, kK2Max>(p.k2)) return "k2 outside [0.5, 2]";
  return nullptr;
}

/// The same for kirya_orifice_rate's own inputs (length, bulk density).
template <Scalar T>
[[nodiscard]] constexpr const char* kirya_orifice_domain_violation(T length_m, T rho_b) noexcept {
  using namespace domain;
  if (!within<kLengthMin, kLengthMax>(length_m)) return "length outside [1, 100] mm";
  if (!within<kBulkMin, kBulkMax>(rho_b)) return "bulk density outside [300, 10000] kg/m^3";
  return nullptr;
}

namespace detail {
template <Scalar T>
[[nodiscard]] Status kirya_validate(const KiryaParams<T>& p) noexcept {
  if (!is_positive(p.g_m_s2) || !is_positive(p.mu) || !is_positive(p.a_m) || !is_positive(p.d_m) ||
      !is_positive(p.kappa) || !is_positive(p.k2)) {
    return Status::invalid_parameter;
  }
  if (!(p.d_m < p.a_m)) return Status::out_of_domain;
  // Outside the envelope of the error bound (domain.hpp).
  if (kirya_domain_violation(p) != nullptr) return Status::out_of_domain;
  return Status::ok;
}

/// K1 (eq 19), chi' (eq 20) and zeta (eq 22). chi' in the cancellation-free form
/// mu + 1/mu - sqrt(1+mu^2) = sqrt(1+mu^2) / (mu (mu + sqrt(1+mu^2))) (exact identity).
template <Scalar T>
void kirya_coefficients(const KiryaParams<T>& p, T& K1, T& chi, T& zeta) noexcept {
  const T one = from_double<T>(1.0);
  const T half = from_double<T>(0.5);
  const T s = sqrt(one + p.mu * p.mu);
  K1 = (p.mu + s) * half;
  chi = s / (p.mu * (p.mu + s));
  const T r = p.kappa * (p.d_m / p.a_m);  // kappa d / a, formed as a ratio first
  zeta = K1 * p.k2 * (r * r) * half;
}
}  // namespace detail

/// Flow rate Q (eq 18) and its coefficients. Eq 18 is evaluated in the identity form
///   K1^{3/2}/(K1-chi') [1 - (chi'/K1)^{3/2}] = (K1 + sqrt(K1 chi') + chi') / (sqrt K1 + sqrt chi')
/// which has no 0/0 at K1 = chi' (mu ~ 0.678), and a^{3/2} sqrt(g) as a * sqrt(a g).
/// invalid_parameter: any input NaN/inf/<= 0; out_of_domain: d >= a, a < 3 d, or an input
/// outside the accepted domain (domain.hpp); overflow: Fix64 range.
template <Scalar T>
[[nodiscard]] Result<KiryaFlow<T>> kirya_flow(const KiryaParams<T>& p) noexcept {
  if (const Status s = detail::kirya_validate(p); s != Status::ok) return fail(s);
  KiryaFlow<T> r{};
  detail::kirya_coefficients(p, r.K1, r.chi, r.zeta);
  const T one = from_double<T>(1.0);
  const T sk = sqrt(r.K1);
  const T sc = sqrt(r.chi);
  const T F = (r.K1 + sk * sc + r.chi) / (sk + sc);
  const T shape = from_double<T>(2.0 / 3.0) * F / sqrt(one + r.zeta);  // O(1) group first
  r.h_c_m = r.K1 * p.a_m * from_double<T>(0.5);
  r.Q_m2_s = shape * sqrt(p.a_m * p.g_m_s2) * p.a_m;
  if (!is_finite(r.Q_m2_s) || !is_finite(r.h_c_m) || !is_finite(r.zeta)) {
    return fail(Status::overflow);
  }
  return r;
}

/// Exit velocity v_e(x) (eq 16) at x in [-a/2, a/2] with y = h_c (1 - 2|x|/a) (eq 11) and
/// sigma2/gamma = chi'|x| (eq 15): v_e = sqrt(2 g (K1 (a/2 - |x|) + chi' |x|)) / sqrt(1 + zeta),
/// the bracket written as a sum of two non-negative terms. Its integral over x is eq 18.
/// out_of_domain: |x| > a/2 (or d >= a, or outside domain.hpp).
template <Scalar T>
[[nodiscard]] Result<T> kirya_exit_velocity(const KiryaParams<T>& p, T x_m) noexcept {
  if (const Status s = detail::kirya_validate(p); s != Status::ok) return fail(s);
  if (!is_finite(x_m)) return fail(Status::invalid_parameter);
  const T half_a = p.a_m * from_double<T>(0.5);
  const T ax = abs(x_m);
  if (ax > half_a) return fail(Status::out_of_domain);
  T K1{};
  T chi{};
  T zeta{};
  detail::kirya_coefficients(p, K1, chi, zeta);
  const T head = K1 * (half_a - ax) + chi * ax;  // y + sigma2/gamma (m)
  const T v = sqrt(from_double<T>(2.0) * p.g_m_s2 * head) / sqrt(from_double<T>(1.0) + zeta);
  if (!is_finite(v)) return fail(Status::overflow);
  return v;
}

/// 3D rectangular orifice a x L. Assumption (as the paper's 10 mm square comparison): the
/// slit result applies per unit length, volume rate = Q L, mass rate = rho_b Q L.
template <Scalar T>
[[nodiscard]] Result<OrificeRate<T>> kirya_orifice_rate(const KiryaParams<T>& p, T length_m,
                                                        const Material<T>& m) noexcept {
  if (!is_positive(length_m)) return fail(Status::invalid_parameter);
  const Result<T> rho_b = bulk_density(m);
  if (!rho_b) return fail(rho_b.error());
  if (kirya_orifice_domain_violation(length_m, *rho_b) != nullptr) {
    return fail(Status::out_of_domain);
  }
  const Result<KiryaFlow<T>> f = kirya_flow(p);
  if (!f) return fail(f.error());
  OrificeRate<T> r{};
  r.volume_rate_m3_s = f->Q_m2_s * length_m;
  r.mass_rate_kg_s = (*rho_b * length_m) * f->Q_m2_s;
  if (!is_finite(r.volume_rate_m3_s) || !is_finite(r.mass_rate_kg_s)) return fail(Status::overflow);
  return r;
}

/// Fig. 7 normalisation at fixed mu: Q(g)/Q(g0) = sqrt(g/g0) exactly (eq 18 is linear in sqrt g).
template <Scalar T>
[[nodiscard]] Result<T> kirya_ratio_same_mu(T g_m_s2, T g0_m_s2) noexcept {
  if (!is_positive(g_m_s2) || !is_positive(g0_m_s2)) return fail(Status::invalid_parameter);
  const T r = sqrt(g_m_s2 / g0_m_s2);
  if (!is_finite(r)) return fail(Status::overflow);
  return r;
}

/// Fig. 7 normalisation by one reference: Q(g, mu) / Q(g0, mu0), all other parameters equal.
/// This is the reading under which Fig. 7 shows a fan of curves (docs/models.md).
template <Scalar T>
[[nodiscard]] Result<T> kirya_ratio_ref_mu(const KiryaParams<T>& p, T g0_m_s2, T mu0) noexcept {
  KiryaParams<T> ref = p;
  ref.g_m_s2 = g0_m_s2;
  ref.mu = mu0;
  const Result<KiryaFlow<T>> q = kirya_flow(p);
  if (!q) return fail(q.error());
  const Result<KiryaFlow<T>> q0 = kirya_flow(ref);
  if (!q0) return fail(q0.error());
  const T r = q->Q_m2_s / q0->Q_m2_s;
  if (!is_finite(r)) return fail(Status::overflow);
  return r;
}

#define DOSEKIT_KIRYA_EXTERN(T)                                                              \
  extern template Result<KiryaFlow<T>> kirya_flow<T>(const KiryaParams<T>&) noexcept;        \
  extern template Result<T> kirya_exit_velocity<T>(const KiryaParams<T>&, T) noexcept;       \
  extern template Result<OrificeRate<T>> kirya_orifice_rate<T>(const KiryaParams<T>&, T,     \
                                                               const Material<T>&) noexcept; \
  extern template Result<T> kirya_ratio_same_mu<T>(T, T) noexcept;                           \
  extern template Result<T> kirya_ratio_ref_mu<T>(const KiryaParams<T>&, T, T) noexcept;
DOSEKIT_KIRYA_EXTERN(float)
DOSEKIT_KIRYA_EXTERN(double)
DOSEKIT_KIRYA_EXTERN(Fix64)
#undef DOSEKIT_KIRYA_EXTERN

}  // namespace dosekit::flight
