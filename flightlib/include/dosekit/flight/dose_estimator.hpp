// Online dose estimator: fuses the load cell (delivered mass) with the flow a model predicts
// at the measured gravity, estimates the flow rate and the time at which the commanded dose
// will be complete, and watches the flow's health (slow at low gravity, jammed, resumed, stale
// or implausible sensors).
//
// Filter. A linear Kalman filter over x = [m, r, c]: delivered mass m (kg), flow rate r (kg/s)
// and the model-correction factor c (true flow / prior flow). Per tick of length dt, with the
// prior p = prior(g) at the measured g (0 when the gate is shut or the hopper jammed):
//   r' = a r + (1 - a) c p,    a = tau / (tau + dt)    (flow relaxes to c p in time tau;
//                                                       implicit Euler: stable for any dt)
//   m' = m + dt (r + r') / 2                           (trapezoid)
//   c' = c                                             (random walk, frozen while not flowing)
// and the load cell measures m. The flow state r lets the flow follow a gravity change at once
// (through p) while c learns slowly how wrong the model is; keeping c separate from r is what
// makes a 0.16 g -> 2 g step trackable within tau instead of within the learning time of c.
//
// Load-cell noise model. A load cell measures the force m g; the station divides by the
// measured g, so the force noise sigma_F becomes a mass noise sigma_F / |g|, beside the part
// that is already in kg after compensation (electronics, quantisation, sigma_e):
//   sigma_m(g)^2 = sigma_e^2 + (sigma_F / max(|g|, 0.01 g0))^2,   x vibration_noise_factor
// (mass_sigma_kg = sigma_e, force_sigma_n = sigma_F) while the vibrator runs. It sets both the
// filter's measurement noise and the jam test's.
//
// Jam detection (flow_change_test.hpp): a CUSUM on the normalised innovations of a scalar
// filter that holds "flow = c p" (flowing) or "flow = 0" (jammed), with c the filter's
// correction; jammed when the flow sits below jam_fraction of c p long enough for the
// false-alarm target (jam_false_alarms_per_h), resumed the same way above resume_fraction.
// The test runs once the gate has been open jam_window_s; its c is a snapshot taken while the
// test agreed with "flowing" (jam_window_s/2 to jam_window_s old; c at the gate's opening until
// then), so the filter's learning during the detection latency cannot hide the stop.
// While jammed the filter's flow model is "no flow" and c is restored to that lagged value, so
// a blockage never teaches the filter that the model is wrong. Beside the CUSUM, a window GLR
// (slope_change_test.hpp) fits the last jam_glr_window_s of gated samples against the expected
// mass and declares the stop when the drop of flow is significant at the other half of the
// false-alarm target: it reaches the signal-to-noise limit far closer than the CUSUM, whose
// tracking filter adapts to the stop (docs/estimator.md).
// Mass decreasing beyond the noise: the slope of an exponentially weighted least-squares fit
// (time constant jam_window_s / 2, running sums, O(1)) below -5 sigma of that slope.
//
// Rules: no heap, no exceptions; fixed memory (Eigen fixed-size 3x3, the GLR's 24 bins and a
// few scalars), and every update() has a fixed, data-independent cost: running sums, one
// CUSUM step and two passes over the GLR's bins per sample, whatever the tick rate or window. Stale
// or invalid inputs are never fed into the state: flagged-invalid or NaN values are skipped,
// load-cell spikes are gated by the innovation, the gravity in use is the median of the last three
// valid accelerometer readings (one spike never reaches the prior), and a sample whose time
// is off the time base is rejected whole.
//
// Time base. A sample is on the time base when 0 < t - t_last <= max_time_step_s (t_last: the
// last accepted sample). Any other time (not finite, not after t_last, or more than
// max_time_step_s ahead) rejects that one sample: stale_input, health time_fault, a counter
// (time_invalid / time_backwards / time_jumps), the state untouched, and t_last kept, so one
// bad stamp never latches: the next sample on the old clock is used at once. The rejected time
// is remembered; when the next sample lies 0 < t - t_rejected <= max_time_step_s after it, the
// clock itself has stepped (forward or back) and the time base is re-initialised there: the
// filter's internal time runs on as if the step had lasted one nominal tick (internal =
// caller's time - offset, the offset absorbing the step), that sample is used, time_rebases
// counts it and the health of that tick is time_fault. So a clock step costs one sample, and
// no sequence of stamps stops the estimator for longer than it keeps sending bad ones.
// Every time the estimate reports (t_s, t_done_s, last_jam_t_s) is on the caller's clock.
// Units. The state and its covariance are in an internal mass unit: kg for float and double
// (their results are those of a kg filter), 2^-10 kg (~1 g) for Fix64, whose step of 2^-32
// would otherwise hold a variance of (0.1 g)^2 = 1e-8 kg^2 in 43 steps; there it is ~1e-2
// units^2. Inputs and the estimate are in kg for every type; the conversions are exact
// (powers of two). Fix64's error against double: tests/flightlib/test_dose_estimator.cpp,
// docs/estimator.md.
// Context: one task; not reentrant, not thread-safe (one instance per dosing station).
#pragma once

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "dosekit/flight/fixed_point.hpp"
#include "dosekit/flight/flow_change_test.hpp"
#include "dosekit/flight/flow_prior.hpp"
#include "dosekit/flight/scalar.hpp"
#include "dosekit/flight/slope_change_test.hpp"
#include "dosekit/flight/status.hpp"
#include "dosekit/flight/units.hpp"

// Eigen's view of Fix64 (the estimator's 3x3 algebra needs +, -, *, / and the constants only).
template <>
struct Eigen::NumTraits<dosekit::flight::Fix64> {
  using Fix64 = dosekit::flight::Fix64;
  using Real = Fix64;
  using NonInteger = Fix64;
  using Literal = Fix64;
  using Nested = Fix64;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 0,
    ReadCost = 1,
    AddCost = 1,
    MulCost = 4
  };
  static constexpr int digits10() { return 9; }
  static constexpr Fix64 epsilon() { return Fix64::from_raw(1); }
  static constexpr Fix64 dummy_precision() { return Fix64::from_raw(1 << 12); }
  static constexpr Fix64 highest() { return Fix64::from_raw(Fix64::kMaxRaw); }
  static constexpr Fix64 lowest() { return Fix64::from_raw(-Fix64::kMaxRaw); }
};

namespace dosekit::flight {

/// Health of the dose, most severe first in the order they are reported.
enum class DoseHealth : std::uint8_t {
  nominal = 0,
  slow,         ///< gravity below Config::slow_g_m_s2: flowing, but slowly
  jammed,       ///< gate open and the expected flow has stopped
  resumed,      ///< flow came back after a jam (held for jam_window_s, then nominal/slow)
  stale,        ///< no usable load-cell or accelerometer data for longer than stale_after_s
  implausible,  ///< NaN with a valid flag, a spike, or mass decreasing beyond the noise
  not_started,  ///< configured, no valid load-cell sample yet
  time_fault,   ///< this tick's time was off the time base: sample rejected, or time base reset
};

[[nodiscard]] constexpr const char* to_string(DoseHealth h) noexcept {
  switch (h) {
    case DoseHealth::nominal:
      return "nominal";
    case DoseHealth::slow:
      return "slow";
    case DoseHealth::jammed:
      return "jammed";
    case DoseHealth::resumed:
      return "resumed";
    case DoseHealth::stale:
      return "stale";
    case DoseHealth::implausible:
      return "implausible";
    case DoseHealth::not_started:
      return "not_started";
    case DoseHealth::time_fault:
      return "time_fault";
  }
  return "unknown";
}

/// One control tick of sensor data.
template <Scalar T>
struct DoseSample {
  T t_s{};         ///< time (s), increasing by at most Config::max_time_step_s per sample
  T accel_m_s2{};  ///< acceleration along the hopper axis, towards the orifice (m/s^2)
  T mass_kg{};     ///< load cell: mass delivered so far (kg)
  bool gate_open = false;
  bool vibrator_on = false;
  bool accel_valid = true;  ///< the sensor's own validity flag
  bool mass_valid = true;
};

template <Scalar T>
struct DoseConfig {
  FlowPrior<T> prior;                               ///< model prior flow at g
  T target_mass_kg = from_double<T>(0.1);           ///< commanded dose (kg)
  T mass_sigma_kg = from_double<T>(1e-3);           ///< load-cell noise in kg (1 sigma, sigma_e)
  T force_sigma_n = T{};                            ///< load-cell force noise (1 sigma, N, sigma_F)
  T accel_sigma_m_s2 = from_double<T>(0.05);        ///< accelerometer noise (1 sigma)
  T tick_s = from_double<T>(0.01);                  ///< nominal tick period (s)
  T flow_tau_s = from_double<T>(0.05);              ///< flow response time (s)
  T flow_noise_rel = from_double<T>(0.2);           ///< flow process noise, x prior, per sqrt(s)
  T correction_sigma0 = from_double<T>(0.3);        ///< initial sigma of c (model trust)
  T correction_noise = from_double<T>(0.02);        ///< drift of c per sqrt(s)
  T jam_window_s = from_double<T>(0.4);             ///< settle after opening, resumed hold (s)
  T jam_fraction = from_double<T>(0.5);             ///< jam test's reference, x expected flow
  T resume_fraction = from_double<T>(0.5);          ///< resume test's reference, x expected flow
  T jam_flow_tolerance = from_double<T>(0.2);       ///< rho: flow deviation the test follows
  T jam_false_alarms_per_h = from_double<T>(1e-4);  ///< design false-alarm rate (per hour)
  T jam_glr_window_s = from_double<T>(3);           ///< span of the slope-change test's fit (s)
  T spike_sigma = from_double<T>(6);                ///< innovation gate (sigmas)
  std::uint16_t spike_reseat_ticks = 10;            ///< consecutive rejects before re-seating m
  T stale_after_s = from_double<T>(0.1);            ///< no valid data this long = stale
  T slow_g_m_s2 = from_double<T>(0.2 * kG0);        ///< below it, "slow" (m/s^2)
  T accel_max_m_s2 = from_double<T>(50);            ///< |a| above it is implausible
  T vibration_noise_factor = from_double<T>(3);     ///< load-cell sigma x this when vibrating
  T max_time_step_s = from_double<T>(1);            ///< a larger step between samples is a clock
                                                    ///< fault (s), > tick_s (see "Time base")
};

/// What the estimator believes after a tick. Never NaN or inf: a time to dose that cannot be
/// predicted (not flowing) has t_done_valid = false and t_done_s = t_done_sd_s = 0.
template <Scalar T>
struct DoseEstimate {
  T t_s{};
  T mass_kg{}, mass_sd_kg{};
  T flow_kg_s{}, flow_sd_kg_s{};
  T correction{}, correction_sd{};
  T prior_flow_kg_s{};  ///< prior p at the gravity used this tick (0 when not flowing)
  T g_used_m_s2{};      ///< the gravity the prior was evaluated at (last good sample)
  T t_done_s{}, t_done_sd_s{};
  bool t_done_valid = false;
  bool dose_complete = false;
  DoseHealth health = DoseHealth::not_started;
  T mass_flow_cov{};  ///< covariance of mass and flow (kg^2/s)
  T mass_noise_kg{};  ///< load-cell sigma assumed this tick (noise model)
  T jam_statistic{};  ///< CUSUM statistic of the flow test (0 = agrees with the held state)
  T jam_threshold{};  ///< its alarm threshold h
  bool jam_detected_now = false;  ///< true on the tick a jam was flagged
  std::uint32_t jam_count = 0;
  T last_jam_t_s{};  ///< time of the latest jam detection
  // Time faults since configure() (see "Time base"); each rejected sample counts once.
  std::uint32_t time_invalid = 0;    ///< rejected: time not finite
  std::uint32_t time_backwards = 0;  ///< rejected: time not after the last accepted one
  std::uint32_t time_jumps = 0;      ///< rejected: more than max_time_step_s ahead
  std::uint32_t time_rebases = 0;    ///< time base re-initialised after a confirmed clock step
};

template <Scalar T>
class DoseEstimator {
 public:
  using Config = DoseConfig<T>;
  using Sample = DoseSample<T>;
  using Estimate = DoseEstimate<T>;

  /// Validates and stores the configuration and resets the state. Errors: invalid_parameter
  /// (a value not finite/positive, no prior, jam_fraction or resume_fraction not in (0, 1),
  /// force_sigma_n < 0, a false-alarm target that gives no finite threshold,
  /// max_time_step_s <= tick_s).
  [[nodiscard]] Status configure(const Config& cfg) noexcept;

  /// One tick. Returns ok when the sample was used entirely; stale_input when the sample was
  /// rejected (its time off the time base, see above) or an input was flagged invalid;
  /// implausible_input when an input was NaN with a valid flag, out of range, or a spike;
  /// not_configured before a successful configure(). In every case estimate() stays finite and
  /// consistent.
  [[nodiscard]] Status update(const Sample& s) noexcept;

  [[nodiscard]] const Estimate& estimate() const noexcept { return m_est; }
  [[nodiscard]] bool configured() const noexcept { return m_configured; }

 private:
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  using Mat3 = Eigen::Matrix<T, 3, 3>;

  // Exponentially weighted least-squares slope of mass against time, by running sums with the
  // times relative to the newest sample and masses relative to the newest, in noise units:
  // sums of w, w t, w t^2, w z, w t z and of w^2, w^2 t, w^2 t^2 (for the slope's variance).
  struct DecaySums {
    T s0{}, s1{}, s2{}, sz{}, stz{}, q0{}, q1{}, q2{}, z_last{}, t_last{}, t_first{};
    bool any = false;
  };
  void slope_reset() noexcept { m_slope = DecaySums{}; }
  void slope_add(T t_s, T mass_kg) noexcept;
  [[nodiscard]] bool slope_decreasing(T t_now) const noexcept;
  [[nodiscard]] T noise_at(T g, bool vibrating) const noexcept;
  [[nodiscard]] T accel_median(T a) noexcept;  // median of the last three valid readings
  // gated: a sample the filter's spike gate let through (the GLR takes only those: one sample
  // can move its z by at most spike_sigma / sqrt(<T,T>), where an unclipped 10 g spike would be
  // an alarm on its own).
  void feed_test(T t_s, T mass_kg, T p, bool gate_open, bool gated) noexcept;

  void reset_state() noexcept;
  [[nodiscard]] bool to_time_base(T t_s, T& t_internal_s) noexcept;  // false: sample rejected
  [[nodiscard]] Status update_on_time_base(const Sample& s, T t_s) noexcept;
  void predict(T dt, T p, bool flowing) noexcept;
  bool measure(T mass_kg, T sigma_kg) noexcept;  // false: gated out as a spike
  void apply_input_changes(T p, T g, bool flowing) noexcept;
  void publish(T t_now, T p, T g, bool flowing, bool implausible, bool stale) noexcept;

  Config m_cfg{};
  bool m_configured = false;
  bool m_started = false;
  Vec3 m_x = Vec3::Zero();
  Mat3 m_P = Mat3::Zero();
  T m_t_last{};                        // internal time of the last sample (see "Time base")
  T m_t_last_in{}, m_t_rejected_in{};  // caller's time of the last accepted / rejected sample
  T m_t_offset{};                      // caller's time - internal time
  bool m_have_time = false, m_have_rejected = false;
  T m_t_mass{};                 // last accepted load-cell time
  T m_t_accel{};                // last accepted accelerometer time
  T m_g_last{};                 // gravity in use: median of the last three valid readings
  std::array<T, 3> m_g_hist{};  // the last three valid accelerometer readings, oldest first
  std::uint8_t m_g_count = 0;
  bool m_have_g = false;
  bool m_gate_was_open = false;
  T m_t_gate_open{};
  bool m_jammed = false;
  T m_t_resumed{};
  bool m_resumed_recent = false;
  T m_t_done_reached{};
  bool m_done_reached = false;
  bool m_decreasing = false;
  std::uint16_t m_rejects = 0;
  T m_sigma_now{};           // load-cell sigma this tick (vibrator raises it)
  T m_p_prev{}, m_g_prev{};  // prior and gravity of the previous tick
  bool m_flowing_prev = false;
  bool m_pending = false;  // a rejected load-cell sample waiting to see if the deviation repeats
  bool m_pending_up = false;
  bool m_pending_in_slope = false;
  T m_pending_t{}, m_pending_mass{};
  DecaySums m_slope{};
  FlowChangeTest<T> m_test{};
  SlopeChangeTest<T> m_glr{};  // the window GLR beside the CUSUM (slope_change_test.hpp)
  T m_threshold{};
  T m_t_test{};  // time of the last sample fed to the test
  T m_t_glr{};   // time of the last sample fed to the GLR
  bool m_test_armed = false;
  T m_c_old{}, m_c_var_old{};  // c and its variance jam_window_s / 2 .. jam_window_s ago
  T m_c_new{}, m_c_var_new{}, m_t_c_new{};  // the newer snapshot and its time
  bool m_c_clean = false;                   // the test has been at rest since m_t_c_new
  T m_noise_unit{};                         // sigma_m at g0 without vibration (the test's unit)
  // Internal mass unit (see "Units" above): kg for float and double, 2^-10 kg for Fix64.
  T m_to_unit{}, m_to_kg{};                       // x 1/unit, x unit (exact: powers of two)
  T m_mass_sigma{}, m_force_sigma{}, m_target{};  // the configuration's, in the internal unit
  Estimate m_est{};
};

}  // namespace dosekit::flight

// The member functions are defined in src/dose_estimator.cpp and instantiated there for float,
// double and Fix64.
