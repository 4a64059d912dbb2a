// DoseEstimator on synthetic logs made from the sqrt(g) law plus seeded noise: time-to-dose
// accuracy, jam detection and clearing latency, gravity-step tracking, and that stale, NaN,
// out-of-order and spiky inputs never corrupt the state. Every test runs for float and double.
#include "dosekit/flight/dose_estimator.hpp"
#include "dosekit/flight/units.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <vector>

namespace {

using dosekit::flight::DoseHealth;
using dosekit::flight::FlowPrior;
using dosekit::flight::Status;

using dosekit::flight::kG0;
constexpr double kMars = 3.71;
constexpr double kRateRef = 0.039;  // kg/s at g0: ~24 g/s at Mars (a 10 mm orifice, Kirya scale)

/// A synthetic dosing run: the true flow is c_true * kRateRef * sqrt(g/g0) while the gate is
/// open and the hopper is not blocked; the load cell adds N(0, sigma_m), the accelerometer
/// N(0, sigma_a). Seeded, so a run is the same every time.
struct Scenario {
  double tick_s = 0.01;
  double t_end_s = 10.0;
  double t_open_s = 0.5;
  double c_true = 0.85;  // the model over-predicts by 18 %: the filter must learn it
  double sigma_m = 1e-3, sigma_a = 0.05;
  std::uint32_t seed = 1;
  std::function<double(double)> g = [](double) { return kMars; };
  std::function<bool(double)> blocked = [](double) { return false; };
};

struct Tick {
  double t, g, flow_true, mass_true, mass_meas, accel_meas;
  bool gate;
};

std::vector<Tick> make_log(const Scenario& sc) {
  std::mt19937 rng(sc.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<Tick> log;
  double mass = 0.0;
  double flow_before = 0.0;  // flow over the interval ending at this tick
  const auto steps = static_cast<int>(std::lround(sc.t_end_s / sc.tick_s));
  for (int i = 0; i <= steps; ++i) {
    const double t = i * sc.tick_s;
    const double g = sc.g(t);
    const bool gate = t >= sc.t_open_s - 1e-9;
    mass += flow_before * sc.tick_s;  // exact for a flow that is constant between ticks
    const double flow = (gate && !sc.blocked(t)) ? sc.c_true * kRateRef * std::sqrt(g / kG0) : 0.0;
    flow_before = flow;
    log.push_back(
        {t, g, flow, mass, mass + sc.sigma_m * n01(rng), g + sc.sigma_a * n01(rng), gate});
  }
  return log;
}

template <class T>
dosekit::flight::DoseConfig<T> make_config(double target_kg, const Scenario& sc,
                                           double rate_ref = kRateRef) {
  using dosekit::flight::from_double;
  dosekit::flight::DoseConfig<T> cfg;
  cfg.prior = FlowPrior<T>::sqrt_law(from_double<T>(rate_ref), from_double<T>(kG0)).value();
  cfg.target_mass_kg = from_double<T>(target_kg);
  cfg.mass_sigma_kg = from_double<T>(sc.sigma_m);
  cfg.accel_sigma_m_s2 = from_double<T>(sc.sigma_a);
  cfg.tick_s = from_double<T>(sc.tick_s);
  return cfg;
}

template <class T>
dosekit::flight::DoseSample<T> sample_of(const Tick& k) {
  using dosekit::flight::from_double;
  dosekit::flight::DoseSample<T> s;
  s.t_s = from_double<T>(k.t);
  s.accel_m_s2 = from_double<T>(k.accel_meas);
  s.mass_kg = from_double<T>(k.mass_meas);
  s.gate_open = k.gate;
  return s;
}

template <class T>
bool all_finite(const dosekit::flight::DoseEstimate<T>& e) {
  const T v[] = {e.t_s,        e.mass_kg,       e.mass_sd_kg,      e.flow_kg_s, e.flow_sd_kg_s,
                 e.correction, e.correction_sd, e.prior_flow_kg_s, e.t_done_s,  e.t_done_sd_s};
  for (T x : v) {
    if (!std::isfinite(static_cast<double>(x))) return false;
  }
  return true;
}

template <class T>
class DoseEstimatorT : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(DoseEstimatorT, Scalars);

TYPED_TEST(DoseEstimatorT, ConfigureRejectsInvalidSettingsAndUpdateNeedsConfigure) {
  using T = TypeParam;
  dosekit::flight::DoseEstimator<T> est;
  dosekit::flight::DoseSample<T> s;
  EXPECT_EQ(est.update(s), Status::not_configured);
  Scenario sc;
  auto cfg = make_config<T>(0.1, sc);
  EXPECT_EQ(est.configure(cfg), Status::ok);
  auto bad = cfg;
  bad.target_mass_kg = std::numeric_limits<T>::quiet_NaN();
  EXPECT_EQ(est.configure(bad), Status::invalid_parameter);
  EXPECT_FALSE(est.configured());  // a failed configure leaves it unconfigured
  bad = cfg;
  bad.prior = FlowPrior<T>{};
  EXPECT_EQ(est.configure(bad), Status::invalid_parameter);
  bad = cfg;
  bad.jam_fraction = static_cast<T>(1);  // the reference must lie between stopped and flowing
  EXPECT_EQ(est.configure(bad), Status::invalid_parameter);
  bad = cfg;
  bad.force_sigma_n = static_cast<T>(-1);
  EXPECT_EQ(est.configure(bad), Status::invalid_parameter);
  bad = cfg;
  bad.mass_sigma_kg = T{};
  EXPECT_EQ(est.configure(bad), Status::invalid_parameter);
  bad = cfg;
  bad.jam_false_alarms_per_h = T{};  // no threshold for a zero false-alarm rate
  EXPECT_EQ(est.configure(bad), Status::invalid_parameter);
  bad = cfg;
  bad.jam_window_s = static_cast<T>(5);  // no sample window any more: any settle time is fine
  EXPECT_EQ(est.configure(bad), Status::ok);
  EXPECT_FALSE(FlowPrior<T>::sqrt_law(T{}, static_cast<T>(kG0)).has_value());
}

TYPED_TEST(DoseEstimatorT, ClosedGateWithSteadyMassEstimatesNoFlowAndNoTime) {
  // Hand-solvable: nothing flows, the load cell reads 10 g exactly. The filter must report
  // 10 g, zero flow, no prediction and no alarm.
  using T = TypeParam;
  dosekit::flight::DoseEstimator<T> est;
  Scenario sc;
  ASSERT_EQ(est.configure(make_config<T>(0.1, sc)), Status::ok);
  for (int i = 0; i < 200; ++i) {
    dosekit::flight::DoseSample<T> s;
    s.t_s = static_cast<T>(i * 0.01);
    s.accel_m_s2 = static_cast<T>(kMars);
    s.mass_kg = static_cast<T>(0.010);
    ASSERT_EQ(est.update(s), Status::ok) << i;
  }
  const auto& e = est.estimate();
  EXPECT_NEAR(static_cast<double>(e.mass_kg), 0.010, 1e-6);
  EXPECT_NEAR(static_cast<double>(e.flow_kg_s), 0.0, 1e-6);
  EXPECT_FALSE(e.t_done_valid);
  EXPECT_EQ(e.health, DoseHealth::nominal);
  EXPECT_EQ(e.jam_count, 0U);
}

TYPED_TEST(DoseEstimatorT, NoiseFreeFlowWithAnExactModelPredictsTheDoseTimeExactly) {
  // c_true = 1 and no noise: after 1 s of flow the predicted completion time must equal
  // t_open + M / r within 0.5 % (a wrong time integration or sign would miss it by far more).
  using T = TypeParam;
  Scenario sc;
  sc.c_true = 1.0;
  sc.sigma_m = 1e-9;
  sc.sigma_a = 1e-9;
  const auto log = make_log(sc);
  auto cfg = make_config<T>(0.15, sc);
  cfg.mass_sigma_kg = static_cast<T>(1e-4);  // the filter still assumes some noise
  dosekit::flight::DoseEstimator<T> est;
  ASSERT_EQ(est.configure(cfg), Status::ok);
  const double r = kRateRef * std::sqrt(kMars / kG0);
  const double t_done_true = sc.t_open_s + 0.15 / r;
  for (const auto& k : log) {
    ASSERT_EQ(est.update(sample_of<T>(k)), Status::ok);
    if (k.t >= sc.t_open_s + 1.0 && k.t < t_done_true - 0.5) {
      const auto& e = est.estimate();
      ASSERT_TRUE(e.t_done_valid) << k.t;
      ASSERT_NEAR(static_cast<double>(e.flow_kg_s), r, 0.005 * r) << k.t;
      ASSERT_NEAR(static_cast<double>(e.t_done_s), t_done_true, 0.005 * (t_done_true - k.t)) << k.t;
    }
  }
  EXPECT_TRUE(est.estimate().dose_complete);
}

TYPED_TEST(DoseEstimatorT, AtMarsGravityTimeToDoseIsWithinFivePercentAfterTwoSecondsOfFlow) {
  // The target. Model 18 % high (c_true = 0.85), 1 g load-cell noise at 100 Hz. From
  // 2 s after the gate opens until 1 s before completion, the predicted remaining time must be
  // within 5 % of the true remaining time. A filter that trusted the model (c frozen at 1)
  // would be 15 % early and fail; one that ignored g would still pass here, which is why the
  // gravity-step test exists.
  using T = TypeParam;
  for (std::uint32_t seed : {1U, 2U, 3U}) {
    Scenario sc;
    sc.seed = seed;
    sc.t_end_s = 12.0;
    const double target = 0.2;
    const auto log = make_log(sc);
    const double r = sc.c_true * kRateRef * std::sqrt(kMars / kG0);
    const double t_done_true = sc.t_open_s + target / r;
    dosekit::flight::DoseEstimator<T> est;
    ASSERT_EQ(est.configure(make_config<T>(target, sc)), Status::ok);
    int checked = 0;
    for (const auto& k : log) {
      ASSERT_EQ(est.update(sample_of<T>(k)), Status::ok);
      const auto& e = est.estimate();
      ASSERT_TRUE(all_finite(e));
      if (k.t >= sc.t_open_s + 2.0 && k.t <= t_done_true - 1.0) {
        ASSERT_TRUE(e.t_done_valid) << k.t;
        const double remaining_true = t_done_true - k.t;
        const double remaining_est = static_cast<double>(e.t_done_s) - k.t;
        ASSERT_NEAR(remaining_est, remaining_true, 0.05 * remaining_true)
            << "seed " << seed << " t " << k.t;
        ASSERT_GT(static_cast<double>(e.t_done_sd_s), 0.0);
        ASSERT_EQ(e.health, DoseHealth::nominal) << k.t;
        ++checked;
      }
    }
    EXPECT_GT(checked, 400);
    EXPECT_NEAR(static_cast<double>(est.estimate().correction), sc.c_true, 0.03);
    EXPECT_TRUE(est.estimate().dose_complete);
    EXPECT_NEAR(static_cast<double>(est.estimate().t_done_s), t_done_true, 0.05);
    EXPECT_EQ(est.estimate().jam_count, 0U);
  }
}

TYPED_TEST(DoseEstimatorT, JamIsFlaggedWithinOneSecondAndClearedWithinOneSecondOfResuming) {
  // Flow stops at 3 s with the gate open and resumes at 5 s. Detection later than 1 s, an
  // alarm before 3 s, a jam that never clears or a second spurious jam all fail.
  using T = TypeParam;
  Scenario sc;
  sc.t_end_s = 8.0;
  sc.blocked = [](double t) { return t >= 3.0 && t < 5.0; };
  const auto log = make_log(sc);
  dosekit::flight::DoseEstimator<T> est;
  ASSERT_EQ(est.configure(make_config<T>(1.0, sc)), Status::ok);
  double t_flag = -1, t_clear = -1;
  double c_before = 0;
  for (const auto& k : log) {
    ASSERT_EQ(est.update(sample_of<T>(k)), Status::ok);
    const auto& e = est.estimate();
    ASSERT_TRUE(all_finite(e));
    if (k.t < 3.0) {
      ASSERT_NE(e.health, DoseHealth::jammed) << k.t;
      c_before = static_cast<double>(e.correction);
    }
    if (e.jam_detected_now && t_flag < 0) t_flag = k.t;
    if (t_flag > 0 && t_clear < 0 && k.t >= 5.0 && e.health != DoseHealth::jammed) {
      t_clear = k.t;
      EXPECT_EQ(e.health, DoseHealth::resumed);
    }
    if (k.t > 3.9 && k.t < 5.0) {
      ASSERT_EQ(e.health, DoseHealth::jammed) << k.t;
      ASSERT_FALSE(e.t_done_valid);  // no promise of a time while blocked
      // While blocked, c is the pre-jam value (restored at detection): without the restore
      // the filter learns "the model is wrong" during the detection latency and this fails
      // (checked by deleting the restore in dose_estimator.cpp).
      ASSERT_NEAR(static_cast<double>(e.correction), c_before, 0.02) << k.t;
    }
  }
  ASSERT_GT(t_flag, 3.0);
  EXPECT_LT(t_flag - 3.0, 1.0);
  ASSERT_GT(t_clear, 5.0);
  EXPECT_LT(t_clear - 5.0, 1.0);
  const auto& e = est.estimate();
  EXPECT_EQ(e.jam_count, 1U);
  EXPECT_NEAR(static_cast<double>(e.last_jam_t_s), t_flag, 1e-4);
  // The jam did not teach the filter that the model is wrong: c is where it was before.
  EXPECT_NEAR(static_cast<double>(e.correction), c_before, 0.05);
  EXPECT_NEAR(static_cast<double>(e.flow_kg_s), log.back().flow_true, 0.05 * log.back().flow_true);
  EXPECT_EQ(e.health, DoseHealth::nominal);
}

TYPED_TEST(DoseEstimatorT, GravityStepFromLunarToTwoGIsTrackedWithinOneSecond) {
  // 0.16 g -> 2 g at t = 4 s while flowing (the paper's Fig. 11 sequence). From 1 s after the
  // step the flow estimate must be within 5 % of the truth; a filter without the prior at the
  // measured g (flow as a pure random walk) needs several seconds and fails.
  using T = TypeParam;
  Scenario sc;
  sc.t_end_s = 7.0;
  sc.g = [](double t) { return t < 4.0 ? 0.16 * kG0 : 2.0 * kG0; };
  const auto log = make_log(sc);
  dosekit::flight::DoseEstimator<T> est;
  ASSERT_EQ(est.configure(make_config<T>(1.0, sc)), Status::ok);
  int checked = 0;
  for (const auto& k : log) {
    ASSERT_EQ(est.update(sample_of<T>(k)), Status::ok);
    const auto& e = est.estimate();
    if (k.t > 3.0 && k.t < 4.0) {
      ASSERT_EQ(e.health, DoseHealth::slow) << k.t;
      ASSERT_NEAR(static_cast<double>(e.flow_kg_s), k.flow_true, 0.05 * k.flow_true)
          << k.t << " c " << e.correction;
    }
    if (k.t >= 4.1 && k.t < 5.0) {
      // The issue asks for 1 s; scaling r by p(g)/p(g_prev) at the step gives it in a tick, and
      // 0.1 s after the step the flow is already within 5 % (relaxation alone would be 13 % off).
      ASSERT_NEAR(static_cast<double>(e.flow_kg_s), k.flow_true, 0.05 * k.flow_true) << k.t;
    }
    if (k.t >= 5.0) {
      ASSERT_EQ(e.health, DoseHealth::nominal) << k.t;
      ASSERT_NEAR(static_cast<double>(e.flow_kg_s), k.flow_true, 0.05 * k.flow_true) << k.t;
      ++checked;
    }
  }
  EXPECT_GT(checked, 150);
  EXPECT_EQ(est.estimate().jam_count, 0U);
}

TYPED_TEST(DoseEstimatorT, StaleNanOutOfOrderAndSpikyInputsNeverCorruptTheState) {
  // The same Mars log twice: clean, and with faults injected (NaN with a valid flag, a 0.3 s
  // load-cell dropout, invalid accelerometer, duplicated and out-of-order times, +50 g and
  // -50 g one-tick spikes). Every output stays finite, each fault gets its status and health,
  // and at the end the faulty run agrees with the clean run (flow within 2 %, completion time
  // within 1 %). Feeding a NaN or a spike into the filter would fail the agreement at once.
  using T = TypeParam;
  Scenario sc;
  sc.t_end_s = 8.0;
  const auto log = make_log(sc);
  dosekit::flight::DoseEstimator<T> clean, faulty;
  ASSERT_EQ(clean.configure(make_config<T>(0.3, sc)), Status::ok);
  ASSERT_EQ(faulty.configure(make_config<T>(0.3, sc)), Status::ok);
  const T nan = std::numeric_limits<T>::quiet_NaN();
  bool saw_stale = false;
  for (std::size_t i = 0; i < log.size(); ++i) {
    const auto s = sample_of<T>(log[i]);
    ASSERT_EQ(clean.update(s), Status::ok);
    const double t = log[i].t;
    auto f = s;
    Status want = Status::ok;
    DoseHealth want_health = DoseHealth::nominal;
    bool check_health = false;
    if (i == 250) {
      f.mass_kg = nan;
      want = Status::implausible_input;
      want_health = DoseHealth::implausible;
      check_health = true;
    } else if (i == 300 || i == 301) {
      f.mass_kg = s.mass_kg + static_cast<T>(i == 300 ? 0.05 : -0.05);
      want = Status::implausible_input;
      want_health = DoseHealth::implausible;
      check_health = true;
    } else if (i >= 400 && i < 430) {
      f.mass_valid = false;
      f.mass_kg = nan;
      want = Status::stale_input;
    } else if (i >= 500 && i < 505) {
      f.accel_valid = false;
      f.accel_m_s2 = static_cast<T>(1e6);
      want = Status::stale_input;
    } else if (i == 600) {
      f.accel_m_s2 = nan;
      want = Status::implausible_input;
    }
    ASSERT_EQ(faulty.update(f), want) << "tick " << i;
    const auto& e = faulty.estimate();
    ASSERT_TRUE(all_finite(e)) << i;
    if (check_health) {
      EXPECT_EQ(e.health, want_health) << i;
    }
    if (i >= 412 && i < 430) {
      EXPECT_EQ(e.health, DoseHealth::stale) << i;  // > 0.1 s without a load-cell value
      saw_stale = true;
    }
    if (i == 700) {
      // Replays: the same time again, then an older time. Rejected, state untouched.
      const auto before = faulty.estimate();
      ASSERT_EQ(faulty.update(f), Status::stale_input);
      auto older = f;
      older.t_s = static_cast<T>(t - 0.5);
      older.mass_kg = static_cast<T>(0);
      ASSERT_EQ(faulty.update(older), Status::stale_input);
      EXPECT_EQ(faulty.estimate().mass_kg, before.mass_kg);
      EXPECT_EQ(faulty.estimate().flow_kg_s, before.flow_kg_s);
    }
  }
  EXPECT_TRUE(saw_stale);
  const auto& a = clean.estimate();
  const auto& b = faulty.estimate();
  EXPECT_NEAR(static_cast<double>(b.flow_kg_s), static_cast<double>(a.flow_kg_s),
              0.02 * static_cast<double>(a.flow_kg_s));
  EXPECT_NEAR(static_cast<double>(b.mass_kg), static_cast<double>(a.mass_kg), 0.002);
  EXPECT_EQ(b.health, DoseHealth::nominal);
  EXPECT_EQ(b.jam_count, 0U);
  ASSERT_TRUE(a.t_done_valid && b.t_done_valid);
  EXPECT_NEAR(static_cast<double>(b.t_done_s), static_cast<double>(a.t_done_s),
              0.01 * static_cast<double>(a.t_done_s));
}

TYPED_TEST(DoseEstimatorT, OneFutureTimestampIsRejectedAndNeverLatches) {
  // A single sample stamped 100 s in the future (a corrupted clock field) amid a clean Mars
  // log: that sample is rejected with stale_input and a health that says so, the very next
  // sample on the old clock is used again, and at the end the run agrees with the clean run.
  // Accepting the future time would reject every later sample (they are all "older").
  using T = TypeParam;
  Scenario sc;
  sc.t_end_s = 6.0;
  const auto log = make_log(sc);
  dosekit::flight::DoseEstimator<T> clean, faulty;
  ASSERT_EQ(clean.configure(make_config<T>(0.3, sc)), Status::ok);
  ASSERT_EQ(faulty.configure(make_config<T>(0.3, sc)), Status::ok);
  for (std::size_t i = 0; i < log.size(); ++i) {
    const auto s = sample_of<T>(log[i]);
    ASSERT_EQ(clean.update(s), Status::ok);
    if (i == 300) {
      auto future = s;
      future.t_s = static_cast<T>(log[i].t + 100.0);
      ASSERT_EQ(faulty.update(future), Status::stale_input);
      EXPECT_EQ(faulty.estimate().health, DoseHealth::time_fault);
      EXPECT_EQ(faulty.estimate().t_s, static_cast<T>(log[i - 1].t));  // state not advanced
      EXPECT_EQ(faulty.estimate().time_jumps, 1U);
    }
    ASSERT_EQ(faulty.update(s), Status::ok) << "tick " << i;
    if (i > 300) {
      ASSERT_EQ(faulty.estimate().health, DoseHealth::nominal) << "tick " << i;
    }
  }
  const auto& a = clean.estimate();
  const auto& b = faulty.estimate();
  EXPECT_NEAR(static_cast<double>(b.flow_kg_s), static_cast<double>(a.flow_kg_s),
              0.01 * static_cast<double>(a.flow_kg_s));
  EXPECT_NEAR(static_cast<double>(b.mass_kg), static_cast<double>(a.mass_kg), 1e-3);
  EXPECT_EQ(b.time_jumps, 1U);
  EXPECT_EQ(b.time_backwards + b.time_invalid + b.time_rebases, 0U);
}

TYPED_TEST(DoseEstimatorT, AClockThatStepsForwardOrBackIsRebasedAfterOneSample) {
  // The caller's clock leaps +100 s, or falls back 2.5 s, at tick 300 and runs on from there.
  // The first stepped sample is rejected and counted; the next one confirms the step,
  // re-initialises the time base (health time_fault on that tick) and is used; from then on
  // every sample is used, the estimate reports the caller's clock, and the run ends where the
  // clean run ends (the stepped run lost one sample), its completion time shifted by the step.
  using T = TypeParam;
  Scenario sc;
  sc.t_end_s = 6.0;
  const auto log = make_log(sc);
  for (const double step_s : {100.0, -2.5}) {
    SCOPED_TRACE(step_s);
    dosekit::flight::DoseEstimator<T> clean, stepped;
    ASSERT_EQ(clean.configure(make_config<T>(0.3, sc)), Status::ok);
    ASSERT_EQ(stepped.configure(make_config<T>(0.3, sc)), Status::ok);
    for (std::size_t i = 0; i < log.size(); ++i) {
      const auto s = sample_of<T>(log[i]);
      ASSERT_EQ(clean.update(s), Status::ok);
      auto f = s;
      if (i >= 300) f.t_s = static_cast<T>(log[i].t + step_s);
      const Status st = stepped.update(f);
      const auto& e = stepped.estimate();
      if (i == 300) {
        ASSERT_EQ(st, Status::stale_input);
        EXPECT_EQ(e.health, DoseHealth::time_fault);
        EXPECT_EQ(step_s > 0 ? e.time_jumps : e.time_backwards, 1U);
      } else if (i == 301) {
        ASSERT_EQ(st, Status::ok);
        EXPECT_EQ(e.health, DoseHealth::time_fault);  // says that the time base moved
        EXPECT_EQ(e.time_rebases, 1U);
      } else {
        ASSERT_EQ(st, Status::ok) << "tick " << i;
        if (i > 301) {
          ASSERT_EQ(e.health, DoseHealth::nominal) << "tick " << i;
        }
      }
      if (i != 300) {
        ASSERT_EQ(e.t_s, f.t_s) << "tick " << i;
      }
    }
    const auto& a = clean.estimate();
    const auto& b = stepped.estimate();
    EXPECT_NEAR(static_cast<double>(b.flow_kg_s), static_cast<double>(a.flow_kg_s),
                0.01 * static_cast<double>(a.flow_kg_s));
    EXPECT_NEAR(static_cast<double>(b.mass_kg), static_cast<double>(a.mass_kg), 1e-3);
    ASSERT_TRUE(a.t_done_valid && b.t_done_valid);
    EXPECT_NEAR(static_cast<double>(b.t_done_s), static_cast<double>(a.t_done_s) + step_s, 0.05);
    EXPECT_EQ(b.time_jumps + b.time_backwards, 1U);
    EXPECT_EQ(b.time_rebases, 1U);
  }
}

TYPED_TEST(DoseEstimatorT, TimesOffEveryBaseAreEachRejectedAndCounted) {
  // NaN, a repeat, a 5 s jump, then a stamp 0.5 s back: four rejected samples, each counted
  // under its reason and each reported as time_fault; none of them is a confirmed step, and
  // the next sample on the old clock is used.
  using T = TypeParam;
  Scenario sc;
  dosekit::flight::DoseEstimator<T> est;
  ASSERT_EQ(est.configure(make_config<T>(0.3, sc)), Status::ok);
  auto at = [](double t) {
    dosekit::flight::DoseSample<T> s;
    s.t_s = static_cast<T>(t);
    s.accel_m_s2 = static_cast<T>(kMars);
    s.mass_kg = static_cast<T>(0.01);
    return s;
  };
  for (int i = 0; i <= 100; ++i) ASSERT_EQ(est.update(at(i * 0.01)), Status::ok);
  const double bad[] = {std::nan(""), 1.0, 6.0, 0.5};
  for (const double t : bad) {
    ASSERT_EQ(est.update(at(t)), Status::stale_input) << t;
    EXPECT_EQ(est.estimate().health, DoseHealth::time_fault) << t;
  }
  const auto& e = est.estimate();
  EXPECT_EQ(e.time_invalid, 1U);
  EXPECT_EQ(e.time_backwards, 2U);
  EXPECT_EQ(e.time_jumps, 1U);
  ASSERT_EQ(est.update(at(1.01)), Status::ok);
  EXPECT_EQ(e.health, DoseHealth::nominal);
  EXPECT_EQ(e.time_rebases, 0U);
  auto cfg = make_config<T>(0.3, sc);
  cfg.max_time_step_s = cfg.tick_s;  // every ordinary step would be a fault
  EXPECT_EQ(est.configure(cfg), Status::invalid_parameter);
}

TYPED_TEST(DoseEstimatorT, MassDecreasingBeyondNoiseIsImplausible) {
  // Gate shut, the load cell drifts down at 20 g/s (a leaking pan, a failing bridge): the
  // window slope is far below -5 sigma, so within the window (0.4 s) health is implausible.
  // With the 1 g noise alone (no drift) it must stay nominal.
  using T = TypeParam;
  for (const double drift : {0.0, -0.02}) {
    dosekit::flight::DoseEstimator<T> est;
    Scenario sc;
    ASSERT_EQ(est.configure(make_config<T>(0.1, sc)), Status::ok);
    std::mt19937 rng(9);
    std::normal_distribution<double> n01(0.0, 1.0);
    int implausible = 0;
    for (int i = 0; i < 200; ++i) {
      dosekit::flight::DoseSample<T> s;
      const double t = i * 0.01;
      s.t_s = static_cast<T>(t);
      s.accel_m_s2 = static_cast<T>(kMars);
      s.mass_kg = static_cast<T>(0.05 + (t > 1.0 ? drift * (t - 1.0) : 0.0) + 1e-3 * n01(rng));
      (void)est.update(s);
      if (est.estimate().health == DoseHealth::implausible) ++implausible;
      if (drift < 0 && t > 1.5) {
        ASSERT_EQ(est.estimate().health, DoseHealth::implausible) << t;
      }
    }
    if (drift == 0.0) {
      EXPECT_EQ(implausible, 0);
    }
  }
}

TYPED_TEST(DoseEstimatorT, PersistentLoadCellStepIsReseatedAfterTheConfiguredTicks) {
  // A real 30 g step (re-tare) is gated as a spike for spike_reseat_ticks, then accepted.
  using T = TypeParam;
  dosekit::flight::DoseEstimator<T> est;
  Scenario sc;
  ASSERT_EQ(est.configure(make_config<T>(0.5, sc)), Status::ok);
  int rejected = 0;
  for (int i = 0; i < 100; ++i) {
    dosekit::flight::DoseSample<T> s;
    s.t_s = static_cast<T>(i * 0.01);
    s.accel_m_s2 = static_cast<T>(kMars);
    s.mass_kg = static_cast<T>(i < 50 ? 0.0 : 0.03);
    if (est.update(s) == Status::implausible_input) ++rejected;
  }
  EXPECT_EQ(rejected, 10);
  EXPECT_NEAR(static_cast<double>(est.estimate().mass_kg), 0.03, 1e-4);
}

TYPED_TEST(DoseEstimatorT, SmallOutletOnMarsJamIsReportedWithinOneSecondOfTheStop) {
  // The failing case of issue 23: a 2 mm outlet, 100 um grains on Mars, about 0.5 g/s, load
  // cell 0.05 g at 100 Hz, flow stopped at 5 s, log to 8 s. The prior is Beverloo's 0.305 g/s
  // (so the filter must learn c = 1.64 first). The window-slope detector with fraction
  // thresholds reported the stop at 5.27 s and then a false resume at 6.98 s; the CUSUM must
  // report it once, within 1 s, and hold it to the end; none before the stop.
  using T = TypeParam;
  for (std::uint32_t seed : {1U, 2U, 3U, 4U, 5U}) {
    Scenario sc;
    sc.seed = seed;
    sc.t_end_s = 8.0;
    sc.sigma_m = 5e-5;
    const double root = std::sqrt(kMars / kG0);
    sc.c_true = 0.5e-3 / (kRateRef * root);  // make_log's flow: 0.5 g/s at Mars
    sc.blocked = [](double t) { return t >= 5.0; };
    const auto log = make_log(sc);
    auto cfg = make_config<T>(0.01, sc);
    cfg.prior =
        FlowPrior<T>::sqrt_law(static_cast<T>(0.305e-3 / root), static_cast<T>(kG0)).value();
    dosekit::flight::DoseEstimator<T> est;
    ASSERT_EQ(est.configure(cfg), Status::ok);
    double t_flag = -1;
    for (const auto& k : log) {
      ASSERT_EQ(est.update(sample_of<T>(k)), Status::ok);
      const auto& e = est.estimate();
      if (k.t < 5.0) ASSERT_NE(e.health, DoseHealth::jammed) << "seed " << seed << " t " << k.t;
      if (e.jam_detected_now && t_flag < 0) t_flag = k.t;
      if (t_flag > 0) ASSERT_EQ(e.health, DoseHealth::jammed) << "seed " << seed << " t " << k.t;
    }
    ASSERT_GT(t_flag, 5.0) << "seed " << seed;
    EXPECT_LT(t_flag - 5.0, 1.0) << "seed " << seed;
    EXPECT_EQ(est.estimate().jam_count, 1U) << "seed " << seed;
  }
}

TYPED_TEST(DoseEstimatorT, JamLatencyInNoiseUnitsDoesNotDependOnTheFlowScale) {
  // The same run at 24 g/s with 1 g noise and at 0.024 g/s with 1 mg noise (everything / 1000)
  // must give the same detection tick: the test works in noise units. The old detector's
  // fractions of kg/s happened to scale too; what it lacked is checked above.
  using T = TypeParam;
  double latency[2] = {-1, -1};
  for (int i = 0; i < 2; ++i) {
    const double f = i == 0 ? 1.0 : 1e-3;
    Scenario sc;
    sc.t_end_s = 5.0;
    sc.blocked = [](double t) { return t >= 3.0; };
    auto log = make_log(sc);
    for (auto& k : log) k.mass_meas *= f;
    auto cfg = make_config<T>(1.0, sc);
    cfg.prior = FlowPrior<T>::sqrt_law(static_cast<T>(kRateRef * f), static_cast<T>(kG0)).value();
    cfg.mass_sigma_kg = static_cast<T>(sc.sigma_m * f);
    dosekit::flight::DoseEstimator<T> est;
    ASSERT_EQ(est.configure(cfg), Status::ok);
    for (const auto& k : log) {
      (void)est.update(sample_of<T>(k));
      if (est.estimate().jam_detected_now && latency[i] < 0) latency[i] = k.t - 3.0;
    }
  }
  ASSERT_GT(latency[0], 0.0);
  EXPECT_NEAR(latency[1], latency[0], 0.011);
}

TYPED_TEST(DoseEstimatorT, OneAccelerometerSpikeNeverReachesThePriorNorTheFlow) {
  // The HIL bench's accelerometer spikes are 5 m/s^2, three times lunar g: taken as they come,
  // +5 passes the gravity-step rule and doubles r for a tick, -5 makes g negative and the prior
  // 0. The estimator uses the median of the last three readings, so neither moves g_used nor
  // the flow; without the median both assertions fail on the spike ticks.
  using T = TypeParam;
  Scenario sc;
  sc.t_end_s = 5.0;
  sc.sigma_a = 0.02;
  sc.g = [](double) { return 0.16 * kG0; };
  const auto clean = make_log(sc);
  auto spiky = clean;
  for (auto& k : spiky) {
    if (std::fabs(k.t - 3.0) < 1e-6) k.accel_meas += 5.0;
    if (std::fabs(k.t - 3.5) < 1e-6) k.accel_meas -= 5.0;
  }
  auto cfg = make_config<T>(1.0, sc);
  dosekit::flight::DoseEstimator<T> a, b;
  ASSERT_EQ(a.configure(cfg), Status::ok);
  ASSERT_EQ(b.configure(cfg), Status::ok);
  for (std::size_t i = 0; i < clean.size(); ++i) {
    (void)a.update(sample_of<T>(clean[i]));
    (void)b.update(sample_of<T>(spiky[i]));
    const auto& e = b.estimate();
    ASSERT_NEAR(static_cast<double>(e.g_used_m_s2), clean[i].g, 0.1) << clean[i].t;
    if (clean[i].t > 2.0) {
      const double fa = static_cast<double>(a.estimate().flow_kg_s);
      ASSERT_NEAR(static_cast<double>(e.flow_kg_s), fa, 0.01 * fa) << clean[i].t;
    }
  }
}

TYPED_TEST(DoseEstimatorT, AStopTheSpikeGateRejectsStillReachesTheJamTestEveryTick) {
  // A well-known flow (20 g/s at 100 Hz, 0.02 g noise, low process noise): after a stop the
  // deficit outgrows the 6-sigma gate within a tick, so the samples are rejected. From the
  // second low one in a row they go to the jam test, which flags the stop 0.05 s after it
  // (asserted < 0.15 s); fed only at the re-seats (every spike_reseat_ticks = 10) it took
  // 0.31-0.40 s on these seeds (measured by removing the feed).
  using T = TypeParam;
  for (std::uint32_t seed : {1U, 2U, 3U}) {
    Scenario sc;
    sc.seed = seed;
    sc.sigma_m = 2e-5;
    sc.t_end_s = 4.0;
    sc.blocked = [](double t) { return t >= 3.0; };
    const auto log = make_log(sc);
    auto cfg = make_config<T>(1.0, sc);
    cfg.flow_noise_rel = static_cast<T>(0.001);
    cfg.correction_noise = static_cast<T>(3e-4);
    dosekit::flight::DoseEstimator<T> est;
    ASSERT_EQ(est.configure(cfg), Status::ok);
    double latency = -1;
    for (const auto& k : log) {
      (void)est.update(sample_of<T>(k));
      if (est.estimate().jam_detected_now && latency < 0) latency = k.t - 3.0;
    }
    ASSERT_GT(latency, 0.0) << seed;
    EXPECT_LT(latency, 0.15) << seed;
    EXPECT_EQ(est.estimate().jam_count, 1U) << seed;
  }
}

TYPED_TEST(DoseEstimatorT, LoadCellNoiseGrowsAsForceNoiseOverGravity) {
  // sigma_m^2 = sigma_e^2 + (sigma_F / g)^2, x 3 with the vibrator: at Mars with sigma_e = 0.1 g
  // and sigma_F = 1 mN: sqrt(1e-8 + (1e-3 / 3.71)^2) = 2.874e-4 kg.
  using T = TypeParam;
  Scenario sc;
  auto cfg = make_config<T>(0.1, sc);
  cfg.mass_sigma_kg = static_cast<T>(1e-4);
  cfg.force_sigma_n = static_cast<T>(1e-3);
  dosekit::flight::DoseEstimator<T> est;
  ASSERT_EQ(est.configure(cfg), Status::ok);
  dosekit::flight::DoseSample<T> s;
  s.accel_m_s2 = static_cast<T>(kMars);
  ASSERT_EQ(est.update(s), Status::ok);
  const double want = std::sqrt(1e-8 + std::pow(1e-3 / kMars, 2));
  EXPECT_NEAR(static_cast<double>(est.estimate().mass_noise_kg), want, 1e-6 * want);
  s.t_s = static_cast<T>(0.01);
  s.vibrator_on = true;
  ASSERT_EQ(est.update(s), Status::ok);
  EXPECT_NEAR(static_cast<double>(est.estimate().mass_noise_kg), 3 * want, 3e-6 * want);
}

TEST(DoseEstimator, FloatAndDoubleAgreeOnTheMarsRun) {
  Scenario sc;
  const auto log = make_log(sc);
  dosekit::flight::DoseEstimator<float> ef;
  dosekit::flight::DoseEstimator<double> ed;
  ASSERT_EQ(ef.configure(make_config<float>(0.2, sc)), Status::ok);
  ASSERT_EQ(ed.configure(make_config<double>(0.2, sc)), Status::ok);
  double worst = 0;
  for (const auto& k : log) {
    (void)ef.update(sample_of<float>(k));
    (void)ed.update(sample_of<double>(k));
    if (k.t > sc.t_open_s + 1.0) {
      const double rel =
          std::abs(static_cast<double>(ef.estimate().flow_kg_s) - ed.estimate().flow_kg_s) /
          ed.estimate().flow_kg_s;
      worst = std::max(worst, rel);
    }
  }
  EXPECT_LT(worst, 1e-3);
}

// Fix64: the same filter in the internal unit of 2^-10 kg (dose_estimator.hpp, "Units"), run
// beside DoseEstimator<double> on the same logs: a steady Mars dose, a jam and its resumption,
// a lunar-to-2 g step, and a bench-scale flow of 0.5 g/s under 0.2 g noise. Per tick: the
// mass and flow differences in units of the double filter's own sigma, the completion time's
// difference relative to the time still to go, and the health; the jam's detection tick.
TEST(DoseEstimatorFix64, FollowsTheDoubleFilterWithinAFractionOfItsOwnSigma) {
  using dosekit::flight::Fix64;
  using dosekit::flight::to_double;
  struct Case {
    const char* name;
    Scenario sc;
    double target_kg, rate_ref;
    double bound = 1e-3;  // worst mass and flow difference allowed (sigma of the double filter)
  };
  std::vector<Case> cases(4);
  cases[0] = {"Mars, 24 g/s", Scenario{}, 0.2, kRateRef};
  cases[1] = {"jam 3-5 s", Scenario{}, 1.0, kRateRef};
  cases[1].sc.t_end_s = 8.0;
  cases[1].sc.blocked = [](double t) { return t >= 3.0 && t < 5.0; };
  // c's snapshots are taken every jam_window_s / 2 on the sample clock; 0.01 s ticks are not
  // exact in Fix64 (nor in binary floats), so a snapshot can fall one tick apart, and the c
  // restored at the jam (hence the flow after the resumption) differs by ~0.7 %: a decision
  // at a tick boundary, not a drift of the arithmetic (with a tick of 1/64 s, exact in both,
  // the same run agrees to 4e-5 sigma).
  cases[1].bound = 0.5;
  cases[2] = {"0.16 -> 2 g0 at 4 s", Scenario{}, 1.0, kRateRef};
  cases[2].sc.t_end_s = 7.0;
  cases[2].sc.g = [](double t) { return t < 4.0 ? 0.16 * kG0 : 2.0 * kG0; };
  cases[3] = {"0.5 g/s, 0.2 g noise", Scenario{}, 0.004, 0.5e-3 / std::sqrt(kMars / kG0)};
  cases[3].sc.c_true = 1.0;
  cases[3].sc.sigma_m = 2e-4;
  cases[3].sc.sigma_a = 0.02;
  cases[3].sc.tick_s = 0.02;
  std::printf(
      "| case | ticks | mass (sigma) | flow (sigma) | t_done (of time to go) | health differs "
      "| jam tick double / Fix64 |\n|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases) {
    const auto log = make_log(c.sc);
    dosekit::flight::DoseEstimator<double> d;
    dosekit::flight::DoseEstimator<Fix64> f;
    ASSERT_EQ(d.configure(make_config<double>(c.target_kg, c.sc, c.rate_ref)), Status::ok);
    ASSERT_EQ(f.configure(make_config<Fix64>(c.target_kg, c.sc, c.rate_ref)), Status::ok);
    double worst_m = 0, worst_r = 0, worst_t = 0;
    int health_diff = 0, jam_d = -1, jam_f = -1, i = 0;
    for (const auto& k : log) {
      ASSERT_EQ(d.update(sample_of<double>(k)), f.update(sample_of<Fix64>(k))) << c.name << k.t;
      const auto& a = d.estimate();
      const auto& b = f.estimate();
      if (a.mass_sd_kg > 0) {
        worst_m = std::max(worst_m, std::fabs(to_double(b.mass_kg) - a.mass_kg) / a.mass_sd_kg);
      }
      if (a.flow_sd_kg_s > 0) {
        worst_r =
            std::max(worst_r, std::fabs(to_double(b.flow_kg_s) - a.flow_kg_s) / a.flow_sd_kg_s);
      }
      if (a.t_done_valid && b.t_done_valid && a.t_done_s - k.t > 0.1) {
        worst_t =
            std::max(worst_t, std::fabs(to_double(b.t_done_s) - a.t_done_s) / (a.t_done_s - k.t));
      }
      health_diff += a.health != b.health ? 1 : 0;
      if (a.jam_detected_now && jam_d < 0) jam_d = i;
      if (b.jam_detected_now && jam_f < 0) jam_f = i;
      ++i;
    }
    std::printf("| %s | %d | %.2g | %.2g | %.2g | %d | %d / %d |\n", c.name, i, worst_m, worst_r,
                worst_t, health_diff, jam_d, jam_f);
    EXPECT_LT(worst_m, c.bound) << c.name;
    EXPECT_LT(worst_r, c.bound) << c.name;
    EXPECT_LT(worst_t, 2e-2 * c.bound) << c.name;
    EXPECT_LE(health_diff, 2) << c.name;
    EXPECT_LE(std::abs(jam_f - jam_d), 1) << c.name;
    EXPECT_EQ(f.estimate().jam_count, d.estimate().jam_count) << c.name;
  }
}

}  // namespace
