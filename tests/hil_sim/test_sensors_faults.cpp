// Bench sensors (noise, bias, quantisation, dropouts) and link fault injection.
#include <gtest/gtest.h>

#include <cmath>

#include "dosekit/flight/space_packet.hpp"
#include "dosekit/hil/faults.hpp"
#include "dosekit/hil/sensors.hpp"

using namespace dosekit::hil;

TEST(Sensors, NoiselessSensorsReportTruthPlusBiasQuantised) {
  SensorConfig c;
  c.accel_noise_m_s2 = 0.0;
  c.load_noise_kg = 0.0;
  c.accel_bias_m_s2 = 0.01;
  c.accel_quant_m_s2 = 0.005;
  c.load_quant_kg = 1e-4;
  Sensors s(c, 1);
  const auto v = s.sample(1.6231, 0.01234, false);
  EXPECT_TRUE(v.accel_valid);
  EXPECT_TRUE(v.load_valid);
  EXPECT_NEAR(v.accel_m_s2, 1.635, 1e-12);  // 1.6331 rounded to 0.005
  EXPECT_NEAR(v.load_kg, 0.0123, 1e-12);
}

TEST(Sensors, NoiseHasTheConfiguredSigmaAndGrowsWhileVibrating) {
  SensorConfig c;
  c.load_quant_kg = 0.0;
  c.accel_quant_m_s2 = 0.0;
  c.accel_bias_m_s2 = 0.0;
  Sensors s(c, 2);
  const int n = 20000;
  double sa = 0, sl = 0, sv = 0;
  for (int i = 0; i < n; ++i) {
    const auto v = s.sample(0.0, 0.0, false);
    sa += v.accel_m_s2 * v.accel_m_s2;
    sl += v.load_kg * v.load_kg;
    const auto w = s.sample(0.0, 0.0, true);
    sv += w.load_kg * w.load_kg;
  }
  // Sample sigma within 3 % (its relative standard error is 1/sqrt(2n) = 0.5 %).
  EXPECT_NEAR(std::sqrt(sa / n), c.accel_noise_m_s2, 0.03 * c.accel_noise_m_s2);
  EXPECT_NEAR(std::sqrt(sl / n), c.load_noise_kg, 0.03 * c.load_noise_kg);
  EXPECT_NEAR(std::sqrt(sv / n), 3.0 * c.load_noise_kg, 0.09 * c.load_noise_kg);
}

TEST(Sensors, DropoutsHappenAtTheConfiguredRate) {
  SensorConfig c;
  c.dropout_p = 0.2;
  Sensors s(c, 3);
  int dropped = 0;
  const int n = 10000;
  for (int i = 0; i < n; ++i) dropped += s.sample(1.0, 0.0, false).accel_valid ? 0 : 1;
  EXPECT_NEAR(dropped / double(n), 0.2, 4.0 * std::sqrt(0.2 * 0.8 / n));
}

TEST(Sensors, RejectsNonsenseConfiguration) {
  SensorConfig c;
  c.rate_hz = 0.0;
  EXPECT_THROW(Sensors(c, 1), std::invalid_argument);
  c = SensorConfig{};
  c.dropout_p = 1.5;
  EXPECT_THROW(Sensors(c, 1), std::invalid_argument);
}

namespace {
Bytes packet(std::uint16_t seq) {
  const std::uint8_t payload[4] = {1, 2, 3, 4};
  dosekit::flight::SpacePacketHeader h;
  h.apid = 0x100;
  h.seq_count = seq;
  Bytes out(16);
  auto n = dosekit::flight::encode_space_packet(h, payload, out);
  out.resize(*n);
  return out;
}
}  // namespace

TEST(Faults, NoFaultsPassesEveryPacketOnceInOrder) {
  FaultInjector f(FaultConfig{}, 1, 0);
  for (std::uint16_t i = 0; i < 10; ++i) {
    const auto out = f.apply(packet(i));
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0], packet(i));
  }
  EXPECT_FALSE(f.flush().has_value());
}

TEST(Faults, DropDuplicateAndReorderDoWhatTheySay) {
  FaultInjector drop({1.0, 0, 0, 0}, 1, 0);
  EXPECT_TRUE(drop.apply(packet(1)).empty());
  EXPECT_EQ(drop.counts().dropped, 1u);

  FaultInjector dup({0, 1.0, 0, 0}, 1, 0);
  const auto two = dup.apply(packet(1));
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0], two[1]);

  FaultInjector re({0, 0, 1.0, 0}, 1, 0);
  EXPECT_TRUE(re.apply(packet(1)).empty());  // held back
  const auto swapped = re.apply(packet(2));  // 2 goes out, then the held 1
  ASSERT_EQ(swapped.size(), 2u);
  EXPECT_EQ(swapped[0], packet(2));
  EXPECT_EQ(swapped[1], packet(1));
}

TEST(Faults, CorruptionFlipsExactlyOneBitAndTheCodecRejectsIt) {
  FaultInjector f({0, 0, 0, 1.0}, 5, 0);
  for (std::uint16_t i = 0; i < 200; ++i) {
    const Bytes good = packet(i);
    const auto out = f.apply(good);
    ASSERT_EQ(out.size(), 1u);
    int bits = 0;
    for (std::size_t k = 0; k < good.size(); ++k) bits += __builtin_popcount(good[k] ^ out[0][k]);
    EXPECT_EQ(bits, 1);
    EXPECT_FALSE(dosekit::flight::decode_space_packet(out[0]).has_value());
  }
}

TEST(Faults, RatesMatchTheProbabilities) {
  FaultInjector f({0.1, 0.05, 0.0, 0.01}, 9, 0);
  const int n = 20000;
  for (int i = 0; i < n; ++i) (void)f.apply(packet(static_cast<std::uint16_t>(i & 0x3FFF)));
  auto near = [n](std::uint64_t count, double p) {
    EXPECT_NEAR(static_cast<double>(count) / n, p, 4.0 * std::sqrt(p * (1 - p) / n));
  };
  near(f.counts().dropped, 0.1);
  near(f.counts().corrupted, 0.9 * 0.01);  // counted on the packets that were not dropped
  EXPECT_GT(f.counts().duplicated, 0u);
  EXPECT_THROW(FaultInjector({1.5, 0, 0, 0}, 1, 0), std::invalid_argument);
}

TEST(Sensors, SpikesHaveTheConfiguredSizeAndRandomSign) {
  SensorConfig c;
  c.accel_noise_m_s2 = 0.0;
  c.load_noise_kg = 0.0;
  c.accel_bias_m_s2 = 0.0;
  c.accel_quant_m_s2 = 0.0;
  c.load_quant_kg = 0.0;
  c.spike_p = 1.0;
  Sensors s(c, 4);
  int up = 0;
  for (int i = 0; i < 200; ++i) {
    const auto v = s.sample(1.0, 0.05, false);
    EXPECT_DOUBLE_EQ(std::fabs(v.accel_m_s2 - 1.0), c.accel_spike_m_s2);
    EXPECT_NEAR(std::fabs(v.load_kg - 0.05), c.load_spike_kg, 1e-15);
    up += v.load_kg > 0.05 ? 1 : 0;
  }
  EXPECT_GT(up, 60);
  EXPECT_LT(up, 140);
}
