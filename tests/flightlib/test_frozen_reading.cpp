// FrozenReading: a reading repeated bit for bit repeat_limit times is frozen, one changed
// value clears it, and quantised noise at the HIL load cell's sigma = 2 LSB never trips L = 12.
#include "dosekit/flight/frozen_reading.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using dosekit::flight::FrozenReading;
using dosekit::flight::Status;

TEST(FrozenReading, TheLimitThIdenticalReadingIsFrozenAndAChangeClearsIt) {
  FrozenReading<double> f;
  EXPECT_FALSE(f.frozen(1.0));  // not configured: never frozen
  EXPECT_EQ(f.configure(1), Status::invalid_parameter);
  ASSERT_EQ(f.configure(4), Status::ok);
  EXPECT_FALSE(f.frozen(0.5));
  EXPECT_FALSE(f.frozen(0.5));
  EXPECT_FALSE(f.frozen(0.5));
  EXPECT_TRUE(f.frozen(0.5));                                  // fourth in a row
  for (int i = 0; i < 70000; ++i) ASSERT_TRUE(f.frozen(0.5));  // saturates, stays frozen
  EXPECT_EQ(f.run(), 4);
  EXPECT_FALSE(f.frozen(std::nextafter(0.5, 1.0)));  // one ulp is a new reading
  EXPECT_EQ(f.run(), 1);
}

TEST(FrozenReading, QuantisedNoiseOfTwoLsbNeverLooksFrozen) {
  // 10^6 readings (5.6 h at 50 Hz) of a constant 50 g under 0.2 g noise and a 0.1 g LSB: the
  // longest run of identical readings stays far below 12.
  FrozenReading<float> f;
  ASSERT_EQ(f.configure(12), Status::ok);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 2e-4);
  std::uint16_t longest = 0;
  for (int i = 0; i < 1000000; ++i) {
    const double v = 1e-4 * std::round((0.05 + noise(rng)) / 1e-4);
    ASSERT_FALSE(f.frozen(static_cast<float>(v))) << i;
    longest = std::max(longest, f.run());
  }
  EXPECT_LT(longest, 9);
}
