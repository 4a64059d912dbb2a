// SlopeChangeTest (slope_change_test.hpp): the normal quantile behind its threshold, the
// calibration of its z under "no change", the detection of a stop near the signal-to-noise
// limit, and that its clock is the expected mass (a gravity profile's fall of flow is no jam).
#include "dosekit/flight/slope_change_test.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace {

using dosekit::flight::normal_upper_quantile;
using dosekit::flight::SlopeChangeTest;
using dosekit::flight::detail::normal_upper_tail;

TEST(SlopeChangeTest, NormalTailAndQuantileMatchTabulatedValues) {
  // Q(z) from tables (Abramowitz and Stegun 26.2; 1 - Phi(z)).
  EXPECT_NEAR(normal_upper_tail(3.0) / 1.3498980316301e-3, 1.0, 1e-9);
  EXPECT_NEAR(normal_upper_tail(5.0) / 2.8665157187919e-7, 1.0, 1e-9);
  EXPECT_NEAR(normal_upper_tail(6.0) / 9.8658764503769e-10, 1.0, 1e-9);
  EXPECT_NEAR(normal_upper_quantile(1.3498980316301e-3), 3.0, 1e-9);
  EXPECT_NEAR(normal_upper_quantile(2.8665157187919e-7), 5.0, 1e-9);
  EXPECT_TRUE(std::isnan(normal_upper_quantile(0.5)));  // below z = 2: out of its range
  EXPECT_TRUE(std::isnan(normal_upper_quantile(0.0)));
}

SlopeChangeTest<double> make_test(double h) {
  SlopeChangeTest<double> t;
  SlopeChangeTest<double>::Config c;
  c.noise_unit_kg = 1.0;
  c.window_s = 3.0;
  c.jam_fraction = 0.5;
  c.threshold = h;
  c.min_before_s = 0.75;
  EXPECT_EQ(t.configure(c), dosekit::flight::Status::ok);
  return t;
}

TEST(SlopeChangeTest, ZIsCalibratedWhenNothingChanges) {
  // A steady flow of 3 noise sigma per second at 50 Hz, 2e4 ticks: each candidate's z is
  // N(0, 1), so the most negative of the up-to-24 candidates falls below -3 on between Q(3)
  // and 24 Q(3) of the ticks. Wrong weights or a wrong projection move it out.
  SlopeChangeTest<double> t = make_test(1e6);  // never alarms: z is read, not acted on
  std::mt19937 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double dt = 0.02, lam = 3.0;
  int below = 0, ticks = 0;
  for (int k = 0; k < 20000; ++k) {
    ASSERT_FALSE(t.observe(dt, lam * dt * k + n01(rng), 1.0, lam));
    if (k > 200) {
      ++ticks;
      below += t.statistic() < -3.0 ? 1 : 0;
    }
  }
  const double q3 = normal_upper_tail(3.0), rate = static_cast<double>(below) / ticks;
  std::printf("P(z_min < -3) per tick %.4g (Q(3) = %.4g, Bonferroni bound %.4g)\n", rate, q3,
              24 * q3);
  EXPECT_GT(rate, q3);
  EXPECT_LT(rate, 24 * q3);
}

TEST(SlopeChangeTest, DetectsAStopAtFourSigmaPerSecondWithinOneSecond) {
  // 3 s of flow at 4 sigma/s, then none; h for 1e-4 false alarms an hour at 50 Hz. The CUSUM
  // of flow_change_test.hpp needs 5-10 sigma/s for the same (docs/estimator.md).
  const double h = normal_upper_quantile(0.5e-4 / (3600.0 / 0.02) / 24.0);
  int detected = 0, early = 0;
  for (std::uint32_t seed = 1; seed <= 200; ++seed) {
    SlopeChangeTest<double> t = make_test(h);
    std::mt19937 rng(seed);
    std::normal_distribution<double> n01(0.0, 1.0);
    const double dt = 0.02, lam = 4.0;
    double m = 0.0;
    for (int k = 0; k < 200; ++k) {
      const double time = k * dt;
      if (time < 3.0) m += lam * dt;
      if (t.observe(dt, m + n01(rng), 1.0, lam)) {
        if (time < 3.0) ++early;
        if (time >= 3.0 && time <= 4.0) ++detected;
        break;
      }
    }
  }
  std::printf("stop at 4 sigma/s: %d of 200 within 1 s, %d before the stop (h = %.3f)\n", detected,
              early, h);
  EXPECT_EQ(early, 0);
  EXPECT_GE(detected, 190);
}

TEST(SlopeChangeTest, ItsClockIsTheExpectedMassSoAGravityFallIsNoJam) {
  // The flow follows a profile that falls to a tenth for 1 s (as p(g) does through a low-g
  // phase) and comes back; the expected flow follows it. Against the expected-mass clock there
  // is nothing to detect; told a constant expected flow instead, the same data raise a jam.
  const double h = 5.0;
  auto run = [&](bool expected_follows) {
    SlopeChangeTest<double> t = make_test(h);
    std::mt19937 rng(3);
    std::normal_distribution<double> n01(0.0, 1.0);
    const double dt = 0.02;
    double m = 0.0;
    for (int k = 0; k < 400; ++k) {
      const double time = k * dt;
      const double flow = (time > 3.0 && time < 4.0) ? 2.0 : 20.0;
      m += flow * dt;
      if (t.observe(dt, m + n01(rng), 1.0, expected_follows ? flow : 20.0)) return true;
    }
    return false;
  };
  EXPECT_FALSE(run(true));
  EXPECT_TRUE(run(false));
}

TEST(SlopeChangeTest, RefusesABadConfiguration) {
  SlopeChangeTest<float> t;
  SlopeChangeTest<float>::Config c{1.0f, 3.0f, 0.5f, 6.0f, 0.75f};
  EXPECT_EQ(t.configure(c), dosekit::flight::Status::ok);
  auto bad = c;
  bad.jam_fraction = 1.0f;
  EXPECT_EQ(t.configure(bad), dosekit::flight::Status::invalid_parameter);
  bad = c;
  bad.min_before_s = 3.0f;  // no candidate could have data before it
  EXPECT_EQ(t.configure(bad), dosekit::flight::Status::invalid_parameter);
  bad = c;
  bad.window_s = 0.0f;
  EXPECT_EQ(t.configure(bad), dosekit::flight::Status::invalid_parameter);
}

}  // namespace
