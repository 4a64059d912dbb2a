// Window-limited generalised likelihood-ratio test for a flow that stops: the load-cell mass,
// in noise units, against the mass the model expects, for a drop of the flow at an unknown time
// (Willsky and Jones 1976, "A generalized likelihood ratio approach to the detection and
// estimation of jumps in linear systems", IEEE TAC 21(1)). It complements the CUSUM of
// flow_change_test.hpp, whose tracking filter adapts to a stop and so reaches its alarm only at
// 5-10 noise sigma of flow per second; this test fits the whole window and is limited by the
// data alone (docs/estimator.md).
//
// The clock of the fit is the expected mass x(t) = integral of the expected flow (noise units):
// under a gravity profile the flow follows p(g), and a fit against time would read every fall
// of g as a stop. Over the last window_s of samples (x and the masses y relative to the newest
// sample, weights w = (sigma_0 / sigma_k)^2):
//   H0: y = a + b x + e              H1(c): y = a + b x + d (x - x_c)_+ + e
// a, b unknown (the level, and the flow as a multiple of the expected one), d the change of
// that multiple at a candidate x_c. With X = (x - x_c)_+ made orthogonal to [1, x] by weighted
// least squares, d_hat = <X, y> / <X, X> and z = <X, y> / sqrt(<X, X>) is N(0, 1) under H0 for
// each candidate (sigma known). A jam is declared at the first sample where, for some candidate,
//   z <= -h   and   the fitted multiple after x_c, b_hat + d_hat, is below jam_fraction,
// h the one-sided normal quantile of alpha = per-tick false-alarm probability / candidates
// (Bonferroni: conservative, the candidates' z are strongly correlated). Where nothing is
// expected to flow (x does not advance: 0 g) the fit has no information and no candidate.
//
// Sufficient statistics per bin. The window is kBins bins of window_s / kBins of time; each
// bin keeps the sums of w, w x, w x^2, w y, w x y relative to its own first sample, so the fit
// over any run of whole bins is exact, and the candidates are the bin starts (a change-time
// resolution of one bin). Each call adds the sample to the newest bin and scans the bins twice
// (totals, then suffix sums with the candidates): a fixed 2 x kBins loop, data-independent,
// no heap. T = float, double, Fix64 (noise units keep the sums near 1..1e5).
// Context: one task; not reentrant (one instance per estimator).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "dosekit/flight/flow_change_test.hpp"
#include "dosekit/flight/scalar.hpp"
#include "dosekit/flight/status.hpp"

namespace dosekit::flight {

namespace detail {
/// Upper tail of the standard normal, Q(z) for z >= 2, without libm: phi(z) times the Mills
/// ratio by its continued fraction 1/(z+ 1/(z+ 2/(z+ 3/(z+ ...)))) to 60 terms (relative error
/// < 1e-12 for z >= 2). Configuration time only.
[[nodiscard]] constexpr double normal_upper_tail(double z) noexcept {
  double frac = 0.0;
  for (int k = 60; k >= 1; --k) frac = k / (z + frac);
  const double mills = 1.0 / (z + frac);
  return exp_config(-0.5 * z * z) * 0.3989422804014327 * mills;
}
}  // namespace detail

/// The z with Q(z) = alpha, for 1e-290 < alpha <= 0.02 (z in [2.05, 36]); bisection, 200
/// bounded steps. NaN outside that range. Configuration time only.
[[nodiscard]] constexpr double normal_upper_quantile(double alpha) noexcept {
  if (!(alpha > 1e-290) || !(alpha <= 0.02)) return __builtin_nan("");
  double lo = 2.0, hi = 37.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (detail::normal_upper_tail(mid) > alpha) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

template <Scalar T>
class SlopeChangeTest {
 public:
  static constexpr std::size_t kBins = 24;

  struct Config {
    T noise_unit_kg{};  ///< sigma_0: the mass unit (kg, or the caller's unit), > 0
    T window_s{};       ///< span of the fit (s), > 0
    T jam_fraction{};   ///< the flow after the change must be below this x expected, (0, 1)
    T threshold{};      ///< h (normal_upper_quantile of the per-candidate alpha), > 0
    T min_before_s{};   ///< a candidate needs this much data before it (s), >= 0
  };

  /// invalid_parameter for a value outside its range. Resets the test.
  [[nodiscard]] Status configure(const Config& c) noexcept {
    const T one = from_double<T>(1.0);
    if (!is_positive(c.noise_unit_kg) || !is_positive(c.window_s) || !is_positive(c.jam_fraction) ||
        !(c.jam_fraction < one) || !is_positive(c.threshold) || !is_finite(c.min_before_s) ||
        c.min_before_s < from_double<T>(0.0) || !(c.min_before_s < c.window_s)) {
      return Status::invalid_parameter;
    }
    m_cfg = c;
    m_inv_unit = one / c.noise_unit_kg;
    m_bin_s = c.window_s / from_double<T>(static_cast<double>(kBins));
    m_configured = true;
    reset();
    return Status::ok;
  }

  /// Forgets the window.
  void reset() noexcept {
    m_bins = {};
    m_count = 0;
    m_newest = 0;
    m_t = m_x = from_double<T>(0.0);
    m_last_z = from_double<T>(0.0);
  }

  /// One load-cell sample: dt_s since the previous one (> 0; the first sample of a window
  /// ignores it), the mass and its noise (kg, sigma > 0), the flow expected over that interval
  /// (kg/s, >= 0). True when a stop is declared at this sample (the window is then reset).
  bool observe(T dt_s, T mass_kg, T sigma_kg, T expected_kg_s) noexcept {
    const T zero = from_double<T>(0.0);
    if (!m_configured || !is_finite(mass_kg) || !is_positive(sigma_kg)) return false;
    if (m_count > 0) {
      if (!is_positive(dt_s)) return false;
      const T lam = is_positive(expected_kg_s) ? expected_kg_s * m_inv_unit : zero;
      m_t = m_t + dt_s;
      m_x = m_x + lam * dt_s;
    }
    const T y = mass_kg * m_inv_unit;
    const T sr = m_cfg.noise_unit_kg / sigma_kg;
    const T w = sr * sr;
    // A new bin when the newest is bin_s old (or there is none).
    if (m_count == 0 || !(m_t - m_bins[m_newest].t0 < m_bin_s)) {
      m_newest = m_count == 0 ? 0 : (m_newest + 1) % kBins;
      if (m_count < kBins) ++m_count;
      m_bins[m_newest] = Bin{};
      m_bins[m_newest].t0 = m_t;
      m_bins[m_newest].x0 = m_x;
      m_bins[m_newest].y0 = y;
    }
    Bin& b = m_bins[m_newest];
    const T xx = m_x - b.x0, yy = y - b.y0;
    b.s0 = b.s0 + w;
    b.s1 = b.s1 + w * xx;
    b.s2 = b.s2 + w * xx * xx;
    b.sy = b.sy + w * yy;
    b.sxy = b.sxy + w * xx * yy;
    // Pass 1: window totals relative to the newest sample (x = 0, y = 0).
    Sums tot{};
    for (std::size_t k = 0; k < m_count; ++k) tot.add(shifted(m_bins[index(k)], y));
    const T det = tot.s0 * tot.s2 - tot.s1 * tot.s1;
    m_last_z = zero;
    if (!(det > zero) || m_count < 4) return false;
    const T t_oldest = m_bins[index(m_count - 1)].t0;
    // Pass 2: suffix sums from the newest bin back; a candidate at each bin start with at least
    // two bins after it and min_before_s of data before it.
    Sums suf{};
    bool alarm = false;
    T z_min = zero;
    for (std::size_t k = 0; k < m_count; ++k) {
      const Bin& bk = m_bins[index(k)];
      suf.add(shifted(bk, y));
      if (k < 2 || bk.t0 - t_oldest < m_cfg.min_before_s) continue;
      const T xc = bk.x0 - m_x;  // <= 0
      // <X,1>, <X,x>, <X,X>, <X,y> with X = x - xc over the suffix.
      const T u0 = suf.s1 - xc * suf.s0;
      const T u1 = suf.s2 - xc * suf.s1;
      const T xx2 = suf.s2 - from_double<T>(2.0) * xc * suf.s1 + xc * xc * suf.s0;
      const T xy = suf.sxy - xc * suf.sy;
      // Orthogonal to [1, x]: subtract the projection, A^-1 = [s2, -s1; -s1, s0] / det.
      const T a_u0 = (tot.s2 * u0 - tot.s1 * u1) / det;
      const T a_u1 = (tot.s0 * u1 - tot.s1 * u0) / det;
      const T nn = xx2 - (u0 * a_u0 + u1 * a_u1);
      if (!(nn > zero)) continue;
      const T ny = xy - (tot.sy * a_u0 + tot.sxy * a_u1);
      const T z = ny / sqrt(nn);
      if (!(z < z_min)) continue;
      z_min = z;
      // The multiple after xc: b_hat + d_hat, b_hat from the fit with d = d_hat.
      const T d_hat = ny / nn;
      const T vy0 = tot.sy - d_hat * u0, vy1 = tot.sxy - d_hat * u1;
      const T b_hat = (tot.s0 * vy1 - tot.s1 * vy0) / det;
      alarm = alarm || (z < -m_cfg.threshold && b_hat + d_hat < m_cfg.jam_fraction);
    }
    m_last_z = z_min;
    if (alarm) reset();
    return alarm;
  }

  /// The most negative candidate z of the last call (0: none, or no evidence of a drop).
  [[nodiscard]] T statistic() const noexcept { return m_last_z; }

 private:
  struct Bin {
    T t0{}, x0{}, y0{};               // the bin's first sample: time, expected mass, mass
    T s0{}, s1{}, s2{}, sy{}, sxy{};  // sums of w, w x, w x^2, w y, w x y relative to it
  };
  struct Sums {
    T s0{}, s1{}, s2{}, sy{}, sxy{};
    void add(const Sums& o) noexcept {
      s0 = s0 + o.s0;
      s1 = s1 + o.s1;
      s2 = s2 + o.s2;
      sy = sy + o.sy;
      sxy = sxy + o.sxy;
    }
  };
  // Bin k newest-first (k = 0 the newest).
  [[nodiscard]] std::size_t index(std::size_t k) const noexcept {
    return (m_newest + kBins - k) % kBins;
  }
  // A bin's sums relative to the newest sample (x = m_x, y = y_now): x' = x + dx, y' = y + dy.
  [[nodiscard]] Sums shifted(const Bin& b, T y_now) const noexcept {
    const T dx = b.x0 - m_x, dy = b.y0 - y_now;
    Sums s;
    s.s0 = b.s0;
    s.s1 = b.s1 + dx * b.s0;
    s.s2 = b.s2 + from_double<T>(2.0) * dx * b.s1 + dx * dx * b.s0;
    s.sy = b.sy + dy * b.s0;
    s.sxy = b.sxy + dx * b.sy + dy * b.s1 + dx * dy * b.s0;
    return s;
  }

  Config m_cfg{};
  bool m_configured = false;
  std::array<Bin, kBins> m_bins{};
  std::size_t m_count = 0, m_newest = 0;
  T m_inv_unit{}, m_bin_s{}, m_t{}, m_x{}, m_last_z{};
};

}  // namespace dosekit::flight
