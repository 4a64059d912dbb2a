// Sequential test for a flow that stops (jam) or comes back (resume), on the load-cell mass,
// against the flow the dose estimator expects. Depends on signal to noise, not on kg/s.
//
// Reference filter. A scalar Kalman filter follows the mass under the hypothesis being held
// ("flowing": flow = lambda, the expected flow; "jammed": flow = 0), in noise units
// (mass / sigma_0, sigma_0 = Config::noise_unit_kg) so that the numbers stay near 1 for float
// and Fix64:
//   x' = x + d,  d = lambda dt / sigma_0 (flowing) or 0 (jammed)
//   P' = P + q,  q = (rho lambda dt / sigma_0)^2 + q_floor,  rho = Config::flow_tolerance_rel
//   y = mass / sigma_0 (relative to the first sample),  R = (sigma_k / sigma_0)^2
//   u = (y - x') / sqrt(S),  S = P' + R       (normalised innovation: N(0, 1) under the hypothesis)
// where sigma_k is this sample's load-cell noise (the estimator's noise model: g and vibrator).
// In steady state P'/sqrt(S) = sqrt(q) (from P' - q = P' R / S), so a flow that differs from the
// hypothesis by (1 - phi) lambda gives innovations of mean -(1 - phi) lambda dt / sqrt(q)
// = -(1 - phi) / rho: the signature of a jam is 1/rho sigma whatever lambda, sigma or the tick,
// and only the time to reach it (1/K ticks, K = P'/S) depends on the signal-to-noise ratio.
//
// CUSUM (Page 1954). Held "flowing":  G = max(0, G - u - kJ),  kJ = (1 - jam_fraction) / rho;
// held "jammed":  G = max(0, G + u - kR),  kR = resume_fraction / rho.  The statistic drifts up
// while the flow is below jam_fraction (resp. above resume_fraction) of lambda, and the event
// is declared when G > h. Under the held hypothesis the increments are N(-k, 1) and the mean
// number of ticks to a false alarm is (Siegmund 1985, Sequential Analysis, eq. 2.57, with the
// 0.583 overshoot correction of a Gaussian random walk):
//   ARL0(h) = (exp(2 k b) - 2 k b - 1) / (2 k^2),   b = h + 1.166
// cusum_threshold() inverts it for a false-alarm target per hour. The innovation is clipped at
// +-(k + h/3), so no one or two samples (a spike that passed the estimator's gate) can raise an
// alarm on their own; the estimate of the change time is the last tick at which G was 0.
//
// Bounded: every call is O(1), no loops, no heap. T = float, double, Fix64.
// Context: one task; not reentrant (one instance per estimator).
#pragma once

#include <cstdint>

#include "dosekit/flight/scalar.hpp"
#include "dosekit/flight/status.hpp"

namespace dosekit::flight {

namespace detail {
/// exp(x) for |x| <= 700 without libm (configuration time: keeps exp/log out of a flight
/// image): exp(x) = exp(x / 2^10)^(2^10), the inner by its Taylor series to x^12 (|x/2^10|
/// < 0.7: truncation < 1e-16 relative), then 10 squarings. Relative error ~1e-13.
[[nodiscard]] constexpr double exp_config(double x) noexcept {
  const double y = x / 1024.0;
  double term = 1.0, sum = 1.0;
  for (int n = 1; n <= 12; ++n) {
    term *= y / n;
    sum += term;
  }
  for (int i = 0; i < 10; ++i) sum *= sum;
  return sum;
}
}  // namespace detail

/// The CUSUM threshold h for reference k (> 0) and an in-control run length of arl_ticks
/// (>= 1) ticks, from Siegmund's approximation above: f(b) = exp(2kb) - 2kb - 1 - 2k^2 A is
/// convex and increasing for b > 0, so b is doubled until f(b) > 0 and Newton then converges
/// monotonically from the right (at most 124 bounded steps; double, configuration time only).
/// Returns NaN for k <= 0, arl_ticks < 1 or a run length beyond exp(700).
[[nodiscard]] constexpr double cusum_threshold(double k, double arl_ticks) noexcept {
  if (!(k > 0.0) || !(arl_ticks >= 1.0) || !(arl_ticks < 1e300)) return __builtin_nan("");
  const double target = 2.0 * k * k * arl_ticks;
  double b = 1.0;
  bool right_of_root = false;
  for (int i = 0; i < 124; ++i) {  // one exp per step: doubling (<= 64), then Newton (<= 60)
    const double x = 2.0 * k * b;
    if (!(x <= 700.0)) return __builtin_nan("");
    const double e = detail::exp_config(x);
    const double f = e - x - 1.0 - target;
    if (!right_of_root) {
      right_of_root = f > 0.0;
      if (!right_of_root) {
        b *= 2.0;
        continue;
      }
    }
    const double step = f / (2.0 * k * (e - 1.0));
    b -= step;
    if (!(step > 1e-13 * b)) break;
  }
  const double h = b - 1.166;
  return h > 0.0 ? h : 0.0;
}

enum class FlowEvent : std::uint8_t { none = 0, jam, resume };

template <Scalar T>
class FlowChangeTest {
 public:
  struct Config {
    T noise_unit_kg{};       ///< sigma_0: the mass unit of the filter (kg), > 0
    T flow_tolerance_rel{};  ///< rho: relative flow deviation followed as noise, > 0
    T jam_fraction{};        ///< reference of the jam test, in (0, 1)
    T resume_fraction{};     ///< reference of the resume test, in (0, 1)
    T threshold{};           ///< h (from cusum_threshold), > 0
  };

  /// invalid_parameter for a value outside its range (see Config). Resets the test.
  [[nodiscard]] Status configure(const Config& c) noexcept {
    const T one = from_double<T>(1.0);
    if (!is_positive(c.noise_unit_kg) || !is_positive(c.flow_tolerance_rel) ||
        !is_positive(c.jam_fraction) || !(c.jam_fraction < one) ||
        !is_positive(c.resume_fraction) || !(c.resume_fraction < one) ||
        !is_positive(c.threshold)) {
      return Status::invalid_parameter;
    }
    m_cfg = c;
    m_k_jam = (one - c.jam_fraction) / c.flow_tolerance_rel;
    m_k_resume = c.resume_fraction / c.flow_tolerance_rel;
    m_inv_unit = one / c.noise_unit_kg;
    m_configured = true;
    reset();
    return Status::ok;
  }

  /// Forgets the filter and the statistic; the hypothesis becomes "flowing".
  void reset() noexcept {
    m_started = false;
    m_jammed = false;
    m_stat = m_x = m_P = m_anchor_kg = from_double<T>(0.0);
  }

  /// One load-cell sample: dt_s since the previous sample fed here (> 0), its mass and noise
  /// (kg, sigma > 0), the expected flow while flowing (kg/s, >= 0). `armed` false (gate shut,
  /// settling after opening) keeps the statistic at 0 while the filter still follows the mass.
  /// Returns the event declared at this sample, if any.
  FlowEvent observe(T dt_s, T mass_kg, T sigma_kg, T expected_kg_s, bool armed) noexcept {
    const T zero = from_double<T>(0.0);
    if (!m_configured || !is_finite(mass_kg) || !is_positive(sigma_kg)) return FlowEvent::none;
    const T sr = sigma_kg * m_inv_unit;
    const T r = sr * sr;
    if (!m_started) {
      m_started = true;
      m_anchor_kg = mass_kg;
      m_x = zero;
      m_P = r;
      m_stat = zero;
      return FlowEvent::none;
    }
    const T lam = is_finite(expected_kg_s) && expected_kg_s > zero ? expected_kg_s : zero;
    const T step = is_positive(dt_s) ? lam * dt_s * m_inv_unit : zero;
    const T sq = m_cfg.flow_tolerance_rel * step;
    // q_floor keeps the gain away from 0 when nothing is expected to flow (1e-6 unit^2/tick).
    const T q = sq * sq + from_double<T>(1e-6);
    m_x = m_x + (m_jammed ? zero : step);
    const T p_pred = m_P + q;
    const T s = p_pred + r;
    const T sd = sqrt(s);
    const T y = (mass_kg - m_anchor_kg) * m_inv_unit;
    const T k = m_jammed ? m_k_resume : m_k_jam;
    const T clip = k + m_cfg.threshold / from_double<T>(3.0);
    T u = (y - m_x) / sd;
    if (u > clip) u = clip;
    if (u < -clip) u = -clip;
    m_x = m_x + (p_pred / s) * (u * sd);
    m_P = p_pred * r / s;
    m_last_u = u;
    if (!armed) {
      m_stat = zero;
      return FlowEvent::none;
    }
    const T g = m_stat + (m_jammed ? u : -u) - k;
    m_stat = g > zero ? g : zero;
    if (m_stat > m_cfg.threshold) {
      m_jammed = !m_jammed;
      m_stat = zero;
      return m_jammed ? FlowEvent::jam : FlowEvent::resume;
    }
    return FlowEvent::none;
  }

  /// Sets the held hypothesis (e.g. "flowing" when the gate shuts) and clears the statistic.
  void hold(bool jammed) noexcept {
    m_jammed = jammed;
    m_stat = from_double<T>(0.0);
  }

  [[nodiscard]] bool jammed() const noexcept { return m_jammed; }
  /// The CUSUM statistic G (0 when the data agree with the held hypothesis).
  [[nodiscard]] T statistic() const noexcept { return m_stat; }
  /// True when G is 0: the latest estimate of "before the change".
  [[nodiscard]] bool at_rest() const noexcept { return !(m_stat > from_double<T>(0.0)); }
  [[nodiscard]] T last_innovation() const noexcept { return m_last_u; }
  [[nodiscard]] T reference_jam() const noexcept { return m_k_jam; }
  [[nodiscard]] T reference_resume() const noexcept { return m_k_resume; }

 private:
  Config m_cfg{};
  bool m_configured = false;
  bool m_started = false;
  bool m_jammed = false;
  T m_k_jam{}, m_k_resume{}, m_inv_unit{};
  T m_anchor_kg{}, m_x{}, m_P{}, m_stat{}, m_last_u{};
};

}  // namespace dosekit::flight
