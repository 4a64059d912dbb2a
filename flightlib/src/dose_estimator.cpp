// DoseEstimator: Kalman filter over [mass, flow, correction] + a CUSUM jam/resume test and a
// running-sum slope (see dose_estimator.hpp for the model). Instantiated for float, double and
// Fix64.
#include "dosekit/flight/dose_estimator.hpp"

#include <limits>

namespace dosekit::flight {
namespace {

template <class T>
bool finite(T v) noexcept {
  if constexpr (std::is_same_v<T, Fix64>) {
    return !v.is_nar();
  } else {
    return v == v && v < static_cast<T>(1e30F) && v > static_cast<T>(-1e30F);
  }
}
// The most negative finite value (numeric_limits has no Fix64).
template <class T>
T lowest() noexcept {
  if constexpr (std::is_same_v<T, Fix64>) {
    return Fix64::from_raw(-Fix64::kMaxRaw);
  } else {
    return -std::numeric_limits<T>::max();
  }
}
// The internal mass unit (dose_estimator.hpp, "Units").
template <class T>
constexpr double kMassUnitKg = std::is_same_v<T, Fix64> ? 0x1p-10 : 1.0;
template <class T>
bool positive(T v) noexcept {
  return finite(v) && v > T{};
}
template <class T>
T abs_of(T v) noexcept {
  return v < T{} ? -v : v;
}
template <class T>
T sqrt_of(T v) noexcept {
  using std::sqrt;
  return v > T{} ? sqrt(v) : T{};
}

}  // namespace

template <Scalar T>
Status DoseEstimator<T>::configure(const Config& cfg) noexcept {
  m_configured = false;
  const T one = from_double<T>(1);
  const bool ok =
      cfg.prior.kind() != FlowPrior<T>::Kind::none && positive(cfg.target_mass_kg) &&
      positive(cfg.mass_sigma_kg) && finite(cfg.force_sigma_n) && !(cfg.force_sigma_n < T{}) &&
      positive(cfg.accel_sigma_m_s2) && positive(cfg.tick_s) && positive(cfg.flow_tau_s) &&
      positive(cfg.flow_noise_rel) && positive(cfg.correction_sigma0) &&
      positive(cfg.correction_noise) && positive(cfg.jam_window_s) && positive(cfg.jam_fraction) &&
      cfg.jam_fraction < one && positive(cfg.resume_fraction) && cfg.resume_fraction < one &&
      positive(cfg.jam_flow_tolerance) && positive(cfg.jam_false_alarms_per_h) &&
      positive(cfg.spike_sigma) && cfg.spike_reseat_ticks > 0 && positive(cfg.stale_after_s) &&
      finite(cfg.slow_g_m_s2) && !(cfg.slow_g_m_s2 < T{}) && positive(cfg.accel_max_m_s2) &&
      finite(cfg.vibration_noise_factor) && !(cfg.vibration_noise_factor < one) &&
      positive(cfg.max_time_step_s) && cfg.max_time_step_s > cfg.tick_s;
  if (!ok) return Status::invalid_parameter;
  // Threshold from the false-alarm target: mean run length in ticks = ticks per hour / rate,
  // for the smaller of the two references (the test that alarms more easily).
  const double rho = to_double(cfg.jam_flow_tolerance);
  const double k_jam = (1.0 - to_double(cfg.jam_fraction)) / rho;
  const double k_res = to_double(cfg.resume_fraction) / rho;
  // The two jam tests share the false-alarm target, half each: the CUSUM's mean run length in
  // ticks = ticks per hour / (rate / 2); the slope-change GLR's per-candidate alpha = (rate / 2)
  // x tick / 3600 s / its kBins candidates (Bonferroni).
  const double ticks_per_h = 3600.0 / to_double(cfg.tick_s);
  const double half_rate = 0.5 * to_double(cfg.jam_false_alarms_per_h);
  const double h = cusum_threshold(k_jam < k_res ? k_jam : k_res, ticks_per_h / half_rate);
  if (!(h > 0.0) || !(h < 1e6)) return Status::invalid_parameter;  // NaN fails both
  const double h_glr = normal_upper_quantile(half_rate / ticks_per_h /
                                             static_cast<double>(SlopeChangeTest<T>::kBins));
  if (!(h_glr > 0.0) || !positive(cfg.jam_glr_window_s)) return Status::invalid_parameter;
  m_cfg = cfg;
  m_to_unit = from_double<T>(1.0 / kMassUnitKg<T>);
  m_to_kg = from_double<T>(kMassUnitKg<T>);
  m_mass_sigma = cfg.mass_sigma_kg * m_to_unit;
  m_force_sigma = cfg.force_sigma_n * m_to_unit;
  m_target = cfg.target_mass_kg * m_to_unit;
  m_threshold = from_double<T>(h);
  m_noise_unit = noise_at(from_double<T>(kG0), false);
  typename FlowChangeTest<T>::Config tc;
  tc.noise_unit_kg = m_noise_unit;
  tc.flow_tolerance_rel = cfg.jam_flow_tolerance;
  tc.jam_fraction = cfg.jam_fraction;
  tc.resume_fraction = cfg.resume_fraction;
  tc.threshold = m_threshold;
  if (m_test.configure(tc) != Status::ok) return Status::invalid_parameter;
  typename SlopeChangeTest<T>::Config gc;
  gc.noise_unit_kg = m_noise_unit;
  gc.window_s = cfg.jam_glr_window_s;
  gc.jam_fraction = cfg.jam_fraction;
  gc.threshold = from_double<T>(h_glr);
  gc.min_before_s = cfg.jam_glr_window_s * from_double<T>(0.25);
  if (m_glr.configure(gc) != Status::ok) return Status::invalid_parameter;
  reset_state();
  m_configured = true;
  return Status::ok;
}

template <Scalar T>
T DoseEstimator<T>::noise_at(T g, bool vibrating) const noexcept {
  const T g_min = from_double<T>(0.01 * kG0);
  const T ga = abs_of(g) > g_min ? abs_of(g) : g_min;
  const T f = m_force_sigma / ga;
  const T s = sqrt_of(m_mass_sigma * m_mass_sigma + f * f);
  return vibrating ? s * m_cfg.vibration_noise_factor : s;
}

template <Scalar T>
T DoseEstimator<T>::accel_median(T a) noexcept {
  // Median of the last three valid readings: one spike (the bench's are 5 m/s^2, 3 g at 0.16
  // g0, which the step rule would otherwise take for a gravity step and multiply into r) never
  // reaches the prior; a real step is followed one reading late. Fewer than three: the newest.
  m_g_hist[0] = m_g_hist[1];
  m_g_hist[1] = m_g_hist[2];
  m_g_hist[2] = a;
  if (m_g_count < 3) ++m_g_count;
  if (m_g_count < 3) return a;
  const T x = m_g_hist[0], y = m_g_hist[1], z = m_g_hist[2];
  const T lo = x < y ? x : y, hi = x < y ? y : x;
  return z < lo ? lo : (z > hi ? hi : z);
}

template <Scalar T>
void DoseEstimator<T>::reset_state() noexcept {
  m_started = false;
  m_x = Vec3(T{}, T{}, from_double<T>(1));
  m_P = Mat3::Zero();
  m_t_mass = m_t_accel = m_g_last = T{};
  m_g_hist = {};
  m_g_count = 0;
  m_t_last = lowest<T>();  // any finite first time is "after" it
  m_t_last_in = m_t_rejected_in = m_t_offset = T{};
  m_have_time = m_have_rejected = false;
  m_have_g = false;
  m_gate_was_open = false;
  m_t_gate_open = T{};
  m_jammed = false;
  m_resumed_recent = false;
  m_t_resumed = T{};
  m_done_reached = false;
  m_t_done_reached = T{};
  m_decreasing = false;
  m_rejects = 0;
  m_p_prev = m_g_prev = T{};
  m_flowing_prev = false;
  m_pending = false;
  m_pending_in_slope = false;
  slope_reset();
  m_test.reset();
  m_glr.reset();
  m_t_test = m_t_glr = T{};
  m_test_armed = false;
  m_c_old = m_c_new = from_double<T>(1);
  m_c_var_old = m_c_var_new = m_cfg.correction_sigma0 * m_cfg.correction_sigma0;
  m_t_c_new = T{};
  m_c_clean = false;
  m_sigma_now = m_noise_unit;
  m_est = Estimate{};
  m_est.correction = from_double<T>(1);
  m_est.correction_sd = m_cfg.correction_sigma0;
}

template <Scalar T>
void DoseEstimator<T>::predict(T dt, T p, bool flowing) noexcept {
  const T half = from_double<T>(0.5), one = from_double<T>(1);
  const T a = m_cfg.flow_tau_s / (m_cfg.flow_tau_s + dt);
  const T pe = flowing ? p : T{};
  Mat3 F;
  F << one, dt * (one + a) * half, dt * (one - a) * pe * half,  //
      T{}, a, (one - a) * pe,                                   //
      T{}, T{}, one;
  m_x = F * m_x;
  // Process noise: flow fluctuates around c p (relative), the accelerometer's noise moves p
  // (sqrt law: dp/p = dg/(2g)), c drifts only while grains flow (unobservable otherwise).
  const T c = abs_of(m_x(2));
  // While jammed the flow model is "none", but the flow may come back any tick: keep the flow
  // uncertainty of c p so that the spike gate does not reject the resumption as an outlier.
  const T flow_scale = (flowing || m_jammed ? p : T{}) * c;
  const T g = m_g_last > m_cfg.accel_sigma_m_s2 ? m_g_last : m_cfg.accel_sigma_m_s2;
  const T sigma_p =
      flowing ? (one - a) * c * p * m_cfg.accel_sigma_m_s2 / (from_double<T>(2) * g) : T{};
  const T floor_rate = from_double<T>(0.01) * m_mass_sigma;  // unit/s per sqrt(s)
  const T q_r = m_cfg.flow_noise_rel * m_cfg.flow_noise_rel * flow_scale * flow_scale * dt +
                floor_rate * floor_rate * dt + sigma_p * sigma_p;
  const T q_m = floor_rate * floor_rate * dt;
  const T q_c = flowing ? m_cfg.correction_noise * m_cfg.correction_noise * dt : T{};
  m_P = F * m_P * F.transpose();
  m_P(0, 0) += q_m;
  m_P(1, 1) += q_r;
  m_P(2, 2) += q_c;
}

template <Scalar T>
bool DoseEstimator<T>::measure(T z, T sigma) noexcept {
  const T r = sigma * sigma;
  const T s = m_P(0, 0) + r;
  const T nu = z - m_x(0);
  if (nu * nu > m_cfg.spike_sigma * m_cfg.spike_sigma * s) return false;
  const Vec3 k = m_P.col(0) / s;
  m_x += k * nu;
  // Joseph form keeps P symmetric positive semi-definite in float.
  Mat3 a = Mat3::Identity();
  a.col(0) -= k;
  m_P = a * m_P * a.transpose() + (k * k.transpose()) * r;
  m_P = (m_P + m_P.transpose()) * from_double<T>(0.5);
  return true;
}

template <Scalar T>
void DoseEstimator<T>::slope_add(T t_s, T mass_kg) noexcept {
  DecaySums& w = m_slope;
  const T z = mass_kg / m_noise_unit;
  if (!w.any) {
    w = DecaySums{};
    w.any = true;
    w.t_first = w.t_last = t_s;
    w.z_last = z;
    w.s0 = w.q0 = from_double<T>(1);
    return;
  }
  const T dt = t_s - w.t_last;
  if (!(dt > T{})) return;
  // Decay with time constant tau (implicit form: bounded for any dt), then move the time
  // origin to the new sample (t_i -> t_i - dt) and the mass origin to it (z_i -> z_i - dz).
  const T tau = from_double<T>(0.5) * m_cfg.jam_window_s;
  const T a = tau / (tau + dt);
  const T a2 = a * a;
  w.s2 = a * (w.s2 - from_double<T>(2) * dt * w.s1 + dt * dt * w.s0);
  w.stz = a * (w.stz - dt * w.sz);
  w.s1 = a * (w.s1 - dt * w.s0);
  w.s0 = a * w.s0;
  w.sz = a * w.sz;
  w.q2 = a2 * (w.q2 - from_double<T>(2) * dt * w.q1 + dt * dt * w.q0);
  w.q1 = a2 * (w.q1 - dt * w.q0);
  w.q0 = a2 * w.q0;
  const T dz = z - w.z_last;
  w.stz -= dz * w.s1;
  w.sz -= dz * w.s0;
  w.s0 += from_double<T>(1);  // the new sample at t = 0, z = 0 adds to s0 and q0 only
  w.q0 += from_double<T>(1);
  w.t_last = t_s;
  w.z_last = z;
}

template <Scalar T>
bool DoseEstimator<T>::slope_decreasing(T t_now) const noexcept {
  const DecaySums& w = m_slope;
  // Enough history: five samples' weight and 0.75 of the window since the sums started.
  if (!w.any || w.s0 < from_double<T>(5) ||
      t_now - w.t_first < from_double<T>(0.75) * m_cfg.jam_window_s) {
    return false;
  }
  const T tm = w.s1 / w.s0;
  const T sxx = w.s2 - tm * w.s1;
  if (!(sxx > T{})) return false;
  const T slope = (w.stz - tm * w.sz) / sxx;  // noise units per second
  // Var(slope) = sigma^2 sum w^2 (t - tm)^2 / sxx^2, sigma in noise units.
  const T wq = w.q2 - from_double<T>(2) * tm * w.q1 + tm * tm * w.q0;
  const T sig = m_sigma_now / m_noise_unit;
  const T sd = sig * sqrt_of(wq > T{} ? wq : T{}) / sxx;
  return slope < -from_double<T>(5) * sd;
}

template <Scalar T>
void DoseEstimator<T>::feed_test(T t_s, T mass_kg, T p, bool gate_open, bool gated) noexcept {
  const bool armed = gate_open && t_s - m_t_gate_open >= m_cfg.jam_window_s;
  if (armed && !m_test_armed) {
    // Start the test on the settled flow: the start-up transient is not a jam.
    m_test.reset();
    m_test.hold(m_jammed);
    m_glr.reset();
  }
  m_test_armed = armed;
  // c for the test: a snapshot from before any change it is looking for. While the flow stops
  // the filter starts to learn "the model is wrong", and the test's expected flow must not
  // follow that during the detection latency. So the snapshots (two, swapped every half
  // window: the older is jam_window_s / 2 to jam_window_s old) advance only while the test is
  // armed, not jammed and at rest on every sample of the half window (its data agreed with
  // "flowing" throughout); until then c is the value at the gate's opening.
  if (!armed || m_jammed || !m_test.at_rest()) m_c_clean = false;
  if (m_c_clean && t_s - m_t_c_new >= from_double<T>(0.5) * m_cfg.jam_window_s) {
    m_c_old = m_c_new;
    m_c_var_old = m_c_var_new;
    m_c_new = m_x(2);
    m_c_var_new = m_P(2, 2);
    m_t_c_new = t_s;
  }
  if (!m_c_clean && armed && !m_jammed && m_test.at_rest()) {
    m_c_clean = true;  // a new half window starts clean
    m_t_c_new = t_s;
  }
  const T c = m_c_old > T{} ? m_c_old : T{};
  const T expected = gate_open ? c * p : T{};
  const T dt = t_s - m_t_test;
  m_t_test = t_s;
  FlowEvent ev = m_test.observe(dt, mass_kg, m_sigma_now, expected, armed);
  // The slope-change GLR watches for a stop while the held state is "flowing" and armed; on a
  // stop the CUSUM is told, so that it watches for the resumption from here.
  if (!armed || m_jammed || ev != FlowEvent::none) {
    m_glr.reset();
    m_t_glr = t_s;
  } else if (gated) {
    const T dt_glr = t_s - m_t_glr;
    m_t_glr = t_s;
    if (m_glr.observe(dt_glr, mass_kg, m_sigma_now, expected)) {
      ev = FlowEvent::jam;
      m_test.hold(true);
    }
  }
  if (ev == FlowEvent::jam) {
    m_jammed = true;
    m_resumed_recent = false;
    ++m_est.jam_count;
    m_est.last_jam_t_s = t_s;
    m_est.jam_detected_now = true;
    // The filter has spent the detection latency learning "the model is wrong": undo that by
    // restoring c from the change-point estimate (taken before the flow stopped).
    m_x(2) = m_c_old;
    m_P(2, 2) = m_c_var_old;
    m_P(0, 2) = m_P(2, 0) = m_P(1, 2) = m_P(2, 1) = T{};
  } else if (ev == FlowEvent::resume) {
    m_jammed = false;
    m_resumed_recent = true;
    m_t_resumed = t_s;
    // The flow came back some ticks before this: re-seat the mass on the sample so that the
    // filter does not learn the mass that arrived meanwhile as "the model is low" (c inflated
    // for seconds, then a false jam as it relaxes), and start the snapshots of c afresh.
    m_x(0) = mass_kg;
    m_P(0, 1) = m_P(1, 0) = m_P(0, 2) = m_P(2, 0) = T{};
    m_P(0, 0) = m_sigma_now * m_sigma_now;
    m_rejects = 0;
    m_pending = false;
    m_c_old = m_c_new = m_x(2);
    m_c_var_old = m_c_var_new = m_P(2, 2);
    m_t_c_new = t_s;
    m_c_clean = false;
  }
}

template <Scalar T>
void DoseEstimator<T>::publish(T t_now, T p, T g, bool flowing, bool implausible,
                               bool stale) noexcept {
  Estimate& e = m_est;
  e.t_s = t_now;
  // The state in kg (x 1 for float and double: their values unchanged).
  const T flow_sd = sqrt_of(m_P(1, 1));
  e.mass_kg = m_x(0) * m_to_kg;
  e.mass_sd_kg = sqrt_of(m_P(0, 0)) * m_to_kg;
  e.flow_kg_s = m_x(1) * m_to_kg;
  e.flow_sd_kg_s = flow_sd * m_to_kg;
  e.mass_flow_cov = m_P(0, 1) * m_to_kg * m_to_kg;
  e.mass_noise_kg = m_sigma_now * m_to_kg;
  e.jam_statistic = m_test.statistic();
  e.jam_threshold = m_threshold;
  e.correction = m_x(2);
  e.correction_sd = sqrt_of(m_P(2, 2));
  e.prior_flow_kg_s = flowing ? p * m_to_kg : T{};
  e.g_used_m_s2 = g;
  const T remaining = m_target - m_x(0);
  if (!m_done_reached && !(remaining > T{})) {
    m_done_reached = true;
    m_t_done_reached = t_now;
  }
  e.dose_complete = m_done_reached;
  e.t_done_valid = false;
  e.t_done_s = e.t_done_sd_s = T{};
  if (m_done_reached) {
    e.t_done_valid = true;
    e.t_done_s = m_t_done_reached;
  } else if (flowing && m_x(1) > from_double<T>(2) * flow_sd && m_x(1) > T{}) {
    // t_done = t + (M - m) / r; first-order propagation of the (m, r) covariance.
    const T r = m_x(1);
    const T j0 = -from_double<T>(1) / r;
    const T j1 = -remaining / (r * r);
    const T var =
        j0 * j0 * m_P(0, 0) + from_double<T>(2) * j0 * j1 * m_P(0, 1) + j1 * j1 * m_P(1, 1);
    const T t_done = t_now + remaining / r;
    if (finite(t_done)) {
      e.t_done_valid = true;
      e.t_done_s = t_done;
      e.t_done_sd_s = sqrt_of(var);
    }
  }
  if (implausible || m_decreasing) {
    e.health = DoseHealth::implausible;
  } else if (stale) {
    e.health = DoseHealth::stale;
  } else if (m_jammed) {
    e.health = DoseHealth::jammed;
  } else if (m_resumed_recent) {
    e.health = DoseHealth::resumed;
  } else if (g < m_cfg.slow_g_m_s2) {
    e.health = DoseHealth::slow;
  } else {
    e.health = DoseHealth::nominal;
  }
}

template <Scalar T>
void DoseEstimator<T>::apply_input_changes(T p, T g, bool flowing) noexcept {
  // The inputs for the next interval are known now. Two of their changes act on the flow at
  // once, as linear maps of the state (covariance mapped alike):
  Mat3 a = Mat3::Identity();
  bool changed = false;
  if (flowing && !m_flowing_prev) {
    // Gate opened (or a jam cleared): the flow starts at the prior, r := c p.
    a(1, 1) = T{};
    a(1, 2) = p;
    changed = true;
  } else if (flowing && m_p_prev > T{} && p > T{} &&
             abs_of(g - m_g_prev) > from_double<T>(6) * m_cfg.accel_sigma_m_s2) {
    // A gravity step beyond the accelerometer noise: the law says r is proportional to p(g),
    // and the grains respond far faster than a tick, so r := r p / p_prev. Smaller changes
    // (noise, slow ramps) are left to the relaxation, so accelerometer noise is not multiplied in.
    a(1, 1) = p / m_p_prev;
    changed = true;
  }
  if (changed) {
    m_x = a * m_x;
    m_P = a * m_P * a.transpose();
  }
  m_p_prev = p;
  m_g_prev = g;
  m_flowing_prev = flowing;
}

template <Scalar T>
bool DoseEstimator<T>::to_time_base(T t, T& t_internal) noexcept {
  // See "Time base" in the header. A step is on a base when 0 < t - t_base <= max_time_step_s.
  const auto on = [this, t](T t_base) {
    const T step = t - t_base;
    return step > T{} && !(step > m_cfg.max_time_step_s);
  };
  bool ok = finite(t);
  if (ok && m_have_time && !on(m_t_last_in)) {
    ok = m_have_rejected && on(m_t_rejected_in);
    if (ok) {
      // The clock stepped at the rejected sample: place that instant one nominal tick after
      // the last accepted one, internal = t - offset.
      m_t_offset += m_t_rejected_in - m_t_last_in - m_cfg.tick_s;
      ++m_est.time_rebases;
    }
  }
  t_internal = t - m_t_offset;
  if (ok && !(t_internal > m_t_last)) ok = false;  // a step below the internal time's resolution
  if (!ok) {
    if (!finite(t)) {
      ++m_est.time_invalid;
    } else if (m_have_time && !(t > m_t_last_in)) {
      ++m_est.time_backwards;
    } else {
      ++m_est.time_jumps;
    }
    m_have_rejected = finite(t);
    m_t_rejected_in = t;
    return false;
  }
  m_have_time = true;
  m_have_rejected = false;
  m_t_last_in = t;
  return true;
}

template <Scalar T>
Status DoseEstimator<T>::update(const Sample& in) noexcept {
  if (!m_configured) return Status::not_configured;
  const std::uint32_t rebases = m_est.time_rebases;
  T t_internal{};
  if (!to_time_base(in.t_s, t_internal)) {
    // Rejected whole: the state (and the estimate's values) stay as they were.
    m_est.health = DoseHealth::time_fault;
    m_est.jam_detected_now = false;
    return Status::stale_input;
  }
  const Status ret = update_on_time_base(in, t_internal);
  // Report on the caller's clock (t_done_s and last_jam_t_s are rewritten on the tick they
  // change, so the offset is added once).
  m_est.t_s = in.t_s;
  if (m_est.t_done_valid) m_est.t_done_s += m_t_offset;
  if (m_est.jam_detected_now) m_est.last_jam_t_s += m_t_offset;
  if (m_est.time_rebases != rebases) m_est.health = DoseHealth::time_fault;
  return ret;
}

template <Scalar T>
Status DoseEstimator<T>::update_on_time_base(const Sample& s, T t_s) noexcept {
  // t_s: the sample's time on the internal time base (s.t_s is on the caller's clock)
  Status ret = Status::ok;
  bool implausible = false;
  if (!s.accel_valid) {
    ret = Status::stale_input;
  } else if (!finite(s.accel_m_s2) || abs_of(s.accel_m_s2) > m_cfg.accel_max_m_s2) {
    ret = Status::implausible_input;
    implausible = true;
  } else {
    m_g_last = accel_median(s.accel_m_s2);
    m_t_accel = t_s;
    m_have_g = true;
  }
  bool mass_ok = false;
  if (!s.mass_valid) {
    if (ret == Status::ok) ret = Status::stale_input;
  } else if (!finite(s.mass_kg)) {
    ret = Status::implausible_input;
    implausible = true;
  } else {
    mass_ok = true;
  }
  const T g = m_have_g ? m_g_last : T{};
  const Sampled<T> prior = m_have_g ? m_cfg.prior.rate_kg_s(g) : Sampled<T>{};
  const T p = prior.status == Status::invalid_parameter ? T{} : prior.value * m_to_unit;
  const T mass = mass_ok ? s.mass_kg * m_to_unit : T{};  // the load cell in the internal unit
  m_sigma_now = noise_at(m_have_g ? g : from_double<T>(kG0), s.vibrator_on);

  if (s.gate_open && !m_gate_was_open) {
    m_t_gate_open = t_s;
    slope_reset();  // the decreasing-mass slope only ever spans one gate state
    m_c_old = m_c_new = m_x(2);
    m_c_var_old = m_c_var_new = m_P(2, 2);
    m_t_c_new = t_s;
  }
  if (!s.gate_open && m_gate_was_open) slope_reset();
  if (!s.gate_open) {
    m_jammed = false;  // a shut gate is not a jam
    m_resumed_recent = false;
    m_test.hold(false);
  }
  m_gate_was_open = s.gate_open;

  if (!m_started) {
    m_t_last = t_s;
    if (!mass_ok) {
      m_est.t_s = t_s;
      m_est.health = DoseHealth::not_started;
      return ret;
    }
    m_started = true;
    m_x = Vec3(mass, T{}, from_double<T>(1));
    m_P = Mat3::Zero();
    m_P(0, 0) = m_sigma_now * m_sigma_now;
    const T r0 = m_cfg.correction_sigma0 * p;
    m_P(1, 1) = r0 * r0 + from_double<T>(1e-4) * m_mass_sigma * m_mass_sigma;
    m_P(2, 2) = m_cfg.correction_sigma0 * m_cfg.correction_sigma0;
    m_t_mass = t_s;
    if (!m_have_g) m_t_accel = t_s;
    m_flowing_prev = false;
    m_p_prev = p;
    m_g_prev = g;
    apply_input_changes(p, g, s.gate_open);
    slope_add(t_s, mass);
    feed_test(t_s, mass, p, s.gate_open, true);
    publish(t_s, p, g, s.gate_open, implausible, !m_have_g);
    return ret;
  }

  // Zero-order hold: the interval (t_prev, t] ran under the previous tick's gate state and
  // gravity, exactly as the sensors reported them then.
  const T dt = t_s - m_t_last;
  m_t_last = t_s;
  predict(dt, m_p_prev, m_flowing_prev);
  m_est.jam_detected_now = false;
  if (mass_ok) {
    const T innovation = mass - m_x(0);
    if (measure(mass, m_sigma_now)) {
      m_rejects = 0;
      m_pending = false;
      m_t_mass = t_s;
      slope_add(t_s, mass);
      feed_test(t_s, mass, p, s.gate_open, true);
    } else {
      ret = Status::implausible_input;
      const bool up = innovation > T{};
      // While jammed, a mass above the no-flow prediction is what a resumption looks like: it
      // goes to the resume test (whose clipping bounds what one or two spikes can add) and the
      // health stays jammed. Otherwise the jam test sees only accepted (or re-seated) samples:
      // two spikes of the same sign in a row are not rare (p^2 / 2 per tick) and must not look
      // like a stop.
      const bool resumption = m_jammed && up;
      // Likewise a mass below the prediction on the second tick in a row, while flowing, is
      // what a stop looks like at a flow the filter knows well (the deficit outgrows the gate
      // within a tick or two): it goes to the jam test. A single spike never does, so an alarm
      // from spikes alone takes more than h / (clip - k) = 3 low ones in a row after the first.
      const bool stop_evidence = !m_jammed && !up && m_pending && !m_pending_up;
      implausible = !resumption;
      if (resumption || stop_evidence) feed_test(t_s, mass, p, s.gate_open, false);
      // A one-tick outlier never reaches the decreasing-mass slope; a deviation that repeats
      // with the same sign on the next tick is a signal (drift, step) and goes in, with its
      // predecessor.
      if (m_pending && m_pending_up == up) {
        if (!m_pending_in_slope) slope_add(m_pending_t, m_pending_mass);
        slope_add(t_s, mass);
        m_pending_in_slope = true;  // later repeats add only themselves
      } else {
        m_pending = true;
        m_pending_up = up;
        m_pending_in_slope = false;
        m_pending_t = t_s;
        m_pending_mass = mass;
      }
      if (++m_rejects >= m_cfg.spike_reseat_ticks) {
        // The "spike" persists: the load cell really moved (bump, re-tare). Re-seat the mass
        // on it rather than reject it forever; the health stays implausible for this tick.
        m_x(0) = mass;
        m_P(0, 1) = m_P(1, 0) = m_P(0, 2) = m_P(2, 0) = T{};
        m_P(0, 0) = m_sigma_now * m_sigma_now;
        m_rejects = 0;
        m_pending = false;
        m_t_mass = t_s;
        if (!resumption && !stop_evidence) feed_test(t_s, mass, p, s.gate_open, false);
      }
    }
  }
  m_decreasing = slope_decreasing(t_s);
  if (m_resumed_recent && t_s - m_t_resumed > m_cfg.jam_window_s) m_resumed_recent = false;
  apply_input_changes(p, g, s.gate_open && !m_jammed);
  const bool stale =
      t_s - m_t_mass > m_cfg.stale_after_s || !m_have_g || t_s - m_t_accel > m_cfg.stale_after_s;
  publish(t_s, p, g, s.gate_open && !m_jammed, implausible, stale);
  return ret;
}

template class DoseEstimator<float>;
template class DoseEstimator<double>;
template class DoseEstimator<Fix64>;

}  // namespace dosekit::flight
