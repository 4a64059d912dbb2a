// Long double reference implementation of the seed paper's equations, written literally (eq 18
// with its K1^{3/2}/(K1 - chi') form, eqs 3-7 as printed, powl for the powers) and independently
// of flightlib's stable forms. Host side only (test vectors generator, envelope tests).
#pragma once

#include <cmath>

namespace dosekit::ref {

using ld = long double;

enum class RefStatus { ok, out_of_domain, layer_exited };

inline ld kirya_K1(ld mu) {
  return (mu + sqrtl(1.0L + mu * mu)) / 2.0L;
}  // eq 19
inline ld kirya_chi(ld mu) {
  return mu + 1.0L / mu - sqrtl(1.0L + mu * mu);
}  // eq 20
inline ld kirya_h_c(ld mu, ld a) {
  return a / 4.0L * (mu + sqrtl(1.0L + mu * mu));
}  // eq 9
inline ld kirya_zeta(ld mu, ld a, ld d, ld kappa, ld k2) {  // eq 21
  return k2 * kappa * kappa * d * d * kirya_h_c(mu, a) / (a * a * a);
}
/// eq 18 as printed.
inline ld kirya_Q(ld g, ld mu, ld a, ld d, ld kappa, ld k2) {
  const ld K1 = kirya_K1(mu);
  const ld chi = kirya_chi(mu);
  const ld zeta = kirya_zeta(mu, a, d, kappa, k2);
  return 2.0L / 3.0L * powl(a, 1.5L) * sqrtl(g) / sqrtl(1.0L + zeta) * powl(K1, 1.5L) / (K1 - chi) *
         (1.0L - powl(chi / K1, 1.5L));
}
/// eq 16 with y from eq 11 and sigma2/gamma from eq 15.
inline ld kirya_v_e(ld g, ld mu, ld a, ld d, ld kappa, ld k2, ld x) {
  const ld y = kirya_h_c(mu, a) * (1.0L - 2.0L * fabsl(x) / a);
  const ld sigma = (1.0L / mu + mu - sqrtl(1.0L + mu * mu)) * fabsl(x);
  return sqrtl(2.0L * g * (y + sigma)) / sqrtl(1.0L + kirya_zeta(mu, a, d, kappa, k2));
}

/// Beverloo: shape 0 circle, 1 square (x 4/pi), 2 slot of length L (exponent 3/2).
inline ld beverloo_W(ld g, ld D, ld d, ld C, ld k, int shape, ld L, ld density, ld porosity) {
  const ld rho_b = density * (1.0L - porosity);
  const ld x = D - k * d;
  if (shape == 2) return C * rho_b * sqrtl(g) * L * powl(x, 1.5L);
  const ld w = C * rho_b * sqrtl(g) * powl(x, 2.5L);
  return shape == 1 ? w * 4.0L / 3.14159265358979323846264338327950288L : w;
}

struct DlaRef {
  RefStatus status;
  ld y, v, h1;
};
/// eqs 3-7 as printed; exited when the root of eq 6 is not real (or zero) or y < 0.
inline DlaRef dla_literal(ld xi, ld Q, ld a, ld alpha, ld h, ld t) {
  const ld ta = tanl(alpha / 2.0L);
  const ld r11 = powl(xi * ta + a / 2.0L + h / 2.0L * ta, 2.0L) - t * Q * ta;
  const ld r12 = powl(xi * ta + a / 2.0L - h / 2.0L * ta, 2.0L) - t * Q * ta;
  if (!(r12 > 0.0L)) return {RefStatus::layer_exited, 0, 0, 0};
  const ld h11 = sqrtl(r11);                                             // eq 5
  const ld h12 = sqrtl(r12);                                             // eq 6
  const ld h1 = (h11 - h12) / ta;                                        // eq 4
  const ld y = h / h1 * (xi + a / (2.0L * ta)) - a / (2.0L * ta);        // eq 3
  const ld v = -0.5L * h * Q / (h1 * h11 * h12) * (xi * ta + a / 2.0L);  // eq 7
  if (y < 0.0L) return {RefStatus::layer_exited, 0, 0, 0};
  return {RefStatus::ok, y, v, h1};
}
/// T_empty as the root of y(t) = 0 of the literal eq 3, by bisection (independent of the closed
/// form). out_of_domain when y is still > 0 where the root of eq 6 stops being real.
inline bool dla_empty_time_by_bisection(ld xi, ld Q, ld a, ld alpha, ld h, ld& t_empty) {
  const ld ta = tanl(alpha / 2.0L);
  const ld lower = xi * ta + a / 2.0L - h / 2.0L * ta;
  ld hi = lower * lower / (Q * ta);  // eq 6 radicand reaches 0
  ld lo = 0.0L;
  auto y_at = [&](ld t) {
    const ld r11 = powl(xi * ta + a / 2.0L + h / 2.0L * ta, 2.0L) - t * Q * ta;
    const ld r12 = powl(lower, 2.0L) - t * Q * ta;
    const ld h11 = sqrtl(r11);
    const ld h12 = sqrtl(r12 > 0.0L ? r12 : 0.0L);
    const ld h1 = (h11 - h12) / ta;
    return h / h1 * (xi + a / (2.0L * ta)) - a / (2.0L * ta);
  };
  if (!(y_at(hi) < 0.0L)) return false;
  for (int i = 0; i < 200; ++i) {
    const ld mid = (lo + hi) / 2.0L;
    if (y_at(mid) > 0.0L) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  t_empty = (lo + hi) / 2.0L;
  return true;
}

/// Mass delivered from t0 to t1 under a piecewise-linear profile (held constant outside), for
/// rate = r_ref sqrt(g/g_ref): per segment (2/(3 s)) ((g0 + s tau)^{3/2} - g0^{3/2}), s = slope.
inline ld profile_g(const double* ts, const double* gs, int n, ld t) {
  if (t <= ts[0]) return gs[0];
  if (t >= ts[n - 1]) return gs[n - 1];
  int i = 1;
  while (t >= ts[i]) ++i;
  return gs[i - 1] + (gs[i] - gs[i - 1]) * (t - ts[i - 1]) / (static_cast<ld>(ts[i]) - ts[i - 1]);
}
inline ld profile_mass(const double* ts, const double* gs, int n, ld r_ref, ld g_ref, ld t0,
                       ld t1) {
  // Breakpoints inside (t0, t1), then integrate each linear piece literally.
  ld total = 0.0L;
  ld a = t0;
  for (int i = 0; i <= n; ++i) {
    const ld b = i < n ? (ts[i] < t1 ? static_cast<ld>(ts[i]) : t1) : t1;
    if (b > a) {
      const ld g0 = profile_g(ts, gs, n, a);
      const ld g1 = profile_g(ts, gs, n, b);
      const ld tau = b - a;
      const ld s = (g1 - g0) / tau;
      const ld piece =
          s == 0.0L ? tau * sqrtl(g0) : 2.0L / (3.0L * s) * (powl(g1, 1.5L) - powl(g0, 1.5L));
      total += piece;
      a = b;
    }
  }
  return r_ref / sqrtl(g_ref) * total;
}
/// Time at which `mass` is delivered from t_start (bisection on profile_mass); false if never.
inline bool dose_time_by_bisection(const double* ts, const double* gs, int n, ld r_ref, ld g_ref,
                                   ld mass, ld t_start, ld& t_done) {
  const ld t_last = ts[n - 1] > t_start ? static_cast<ld>(ts[n - 1]) : t_start;
  const ld m_last = profile_mass(ts, gs, n, r_ref, g_ref, t_start, t_last);
  if (m_last < mass) {
    const ld g_end = gs[n - 1];
    if (!(g_end > 0.0L)) return false;
    t_done = t_last + (mass - m_last) / (r_ref * sqrtl(g_end / g_ref));
    return true;
  }
  ld lo = t_start;
  ld hi = t_last;
  for (int i = 0; i < 200; ++i) {
    const ld mid = (lo + hi) / 2.0L;
    if (profile_mass(ts, gs, n, r_ref, g_ref, t_start, mid) < mass) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  t_done = (lo + hi) / 2.0L;
  return true;
}

}  // namespace dosekit::ref
