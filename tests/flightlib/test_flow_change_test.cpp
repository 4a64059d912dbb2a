// FlowChangeTest (flow_change_test.hpp): the CUSUM threshold inverts Siegmund's ARL equation;
// on a seeded stream that flows, stops and flows again, the test declares one jam and one
// resume in the right segments for float, double and Fix64 (noise units keep Fix64 in range),
// and Fix64 and float declare them at the same ticks as double.
#include "dosekit/flight/flow_change_test.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "dosekit/flight/fixed_point.hpp"
#include "dosekit/flight/scalar.hpp"

namespace {

using dosekit::flight::cusum_threshold;
using dosekit::flight::Fix64;
using dosekit::flight::FlowChangeTest;
using dosekit::flight::FlowEvent;
using dosekit::flight::from_double;
using dosekit::flight::Status;

double siegmund_arl(double k, double h) {
  const double b = h + 1.166;
  return (std::exp(2 * k * b) - 2 * k * b - 1) / (2 * k * k);
}

TEST(FlowChangeTest, ThresholdInvertsSiegmundsRunLengthEquation) {
  for (double k : {0.5, 1.0, 2.5, 4.0}) {
    for (double arl : {1e3, 1e6, 3.6e9}) {
      const double h = cusum_threshold(k, arl);
      ASSERT_GT(h, 0.0);
      EXPECT_NEAR(siegmund_arl(k, h) / arl, 1.0, 1e-9) << k << " " << arl;
    }
  }
  // The design point of the estimator's defaults: k = 2.5, 100 Hz, 1e-4 per hour.
  EXPECT_NEAR(cusum_threshold(2.5, 3.6e5 / 1e-4), 3.740, 1e-3);
  EXPECT_TRUE(std::isnan(cusum_threshold(0.0, 1e6)));
  EXPECT_TRUE(std::isnan(cusum_threshold(1.0, 0.5)));
}

struct Events {
  std::vector<long> jam, resume;
};

// 0.5 g/s with 0.05 g noise at 100 Hz (the small outlet): flows 0..3 s, stopped
// 3..6 s, flows 6..9 s. Masses in kg, as a flight caller passes them.
template <class T>
Events run_stream(std::uint32_t seed) {
  FlowChangeTest<T> test;
  typename FlowChangeTest<T>::Config c;
  const double sigma = 5e-5, flow = 5e-4, dt = 0.01;
  c.noise_unit_kg = from_double<T>(sigma);
  c.flow_tolerance_rel = from_double<T>(0.2);
  c.jam_fraction = from_double<T>(0.5);
  c.resume_fraction = from_double<T>(0.5);
  c.threshold = from_double<T>(cusum_threshold(2.5, 3.6e5 / 1e-4));
  EXPECT_EQ(test.configure(c), Status::ok);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  Events ev;
  double mass = 0.01;
  for (long i = 0; i < 900; ++i) {
    const double t = static_cast<double>(i) * dt;
    if (i > 0 && !(t > 3.0 + 1e-9 && t <= 6.0 + 1e-9)) mass += flow * dt;
    const FlowEvent e = test.observe(from_double<T>(dt), from_double<T>(mass + sigma * n01(rng)),
                                     from_double<T>(sigma), from_double<T>(flow), t >= 0.4);
    if (e == FlowEvent::jam) ev.jam.push_back(i);
    if (e == FlowEvent::resume) ev.resume.push_back(i);
  }
  return ev;
}

template <class T>
class FlowChangeTestT : public ::testing::Test {};
using Scalars = ::testing::Types<float, double, Fix64>;
TYPED_TEST_SUITE(FlowChangeTestT, Scalars);

TYPED_TEST(FlowChangeTestT, OneJamAndOneResumeEachWithinASecond) {
  for (std::uint32_t seed : {1U, 2U, 3U, 4U}) {
    const Events ev = run_stream<TypeParam>(seed);
    ASSERT_EQ(ev.jam.size(), 1U) << seed;
    ASSERT_EQ(ev.resume.size(), 1U) << seed;
    EXPECT_GT(ev.jam[0], 300);
    EXPECT_LE(ev.jam[0], 400);  // within 1 s of the stop
    EXPECT_GT(ev.resume[0], 600);
    EXPECT_LE(ev.resume[0], 700);
  }
}

TYPED_TEST(FlowChangeTestT, DeclaresAtTheSameTicksAsDouble) {
  for (std::uint32_t seed : {1U, 7U}) {
    const Events a = run_stream<TypeParam>(seed);
    const Events b = run_stream<double>(seed);
    EXPECT_EQ(a.jam, b.jam) << seed;
    EXPECT_EQ(a.resume, b.resume) << seed;
  }
}

TEST(FlowChangeTest, RejectsReferencesOutsideTheUnitIntervalAndANonPositiveThreshold) {
  FlowChangeTest<double> t;
  FlowChangeTest<double>::Config c{1e-4, 0.2, 0.5, 0.5, 3.0};
  EXPECT_EQ(t.configure(c), Status::ok);
  auto bad = c;
  bad.jam_fraction = 1.0;
  EXPECT_EQ(t.configure(bad), Status::invalid_parameter);
  bad = c;
  bad.resume_fraction = 0.0;
  EXPECT_EQ(t.configure(bad), Status::invalid_parameter);
  bad = c;
  bad.threshold = 0.0;
  EXPECT_EQ(t.configure(bad), Status::invalid_parameter);
  bad = c;
  bad.noise_unit_kg = -1.0;
  EXPECT_EQ(t.configure(bad), Status::invalid_parameter);
}

}  // namespace
