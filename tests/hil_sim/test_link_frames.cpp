// HIL link payloads (flightlib link_frames.hpp): exact byte layout, round trips, rejection of
// malformed payloads, 14-bit sequence comparison.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <limits>

#include "dosekit/flight/link_frames.hpp"

namespace lk = dosekit::flight::link;
using dosekit::flight::Status;

TEST(LinkFrames, SensorFrameHasTheDocumentedBigEndianLayout) {
  lk::SensorFrame f;
  f.tick = 0x01020304;
  f.t_ms = 0x0A0B0C0D;
  f.accel_m_s2 = 1.0f;  // 0x3F800000
  f.load_kg = -2.0f;    // 0xC0000000
  f.flags = lk::kAccelValid | lk::kGateOpen;
  std::array<std::uint8_t, lk::kSensorFrameSize> b{};
  ASSERT_EQ(lk::encode(f, b).value(), lk::kSensorFrameSize);
  const std::array<std::uint8_t, 17> want = {1,    2, 3, 4,    0x0A, 0x0B, 0x0C, 0x0D, 0x3F,
                                             0x80, 0, 0, 0xC0, 0,    0,    0,    0x05};
  EXPECT_EQ(b, want);
}

TEST(LinkFrames, EveryFrameRoundTrips) {
  std::array<std::uint8_t, 64> b{};
  lk::Telemetry t;
  t.tick = 77;
  t.t_ms = 1540;
  t.flow_kg_s = 1.25e-3f;
  t.flow_sigma_kg_s = 1e-5f;
  t.mass_kg = 0.0421f;
  t.time_to_dose_s = 12.5f;
  t.time_to_dose_sigma_s = 0.25f;
  t.health = lk::LinkHealth::jammed;
  t.flags = lk::kTtdValid | lk::kDoseDone;
  t.frames_accepted = 70;
  t.packets_rejected = 7;
  t.stale_steps = 3;
  auto n = lk::encode(t, b);
  ASSERT_EQ(n.value(), lk::kTelemetrySize);
  auto t2 = lk::decode_telemetry(std::span<const std::uint8_t>(b.data(), *n));
  ASSERT_TRUE(t2.has_value());
  EXPECT_EQ(t2->tick, 77u);
  EXPECT_EQ(t2->flow_kg_s, 1.25e-3f);
  EXPECT_EQ(t2->health, lk::LinkHealth::jammed);
  EXPECT_EQ(t2->packets_rejected, 7u);
  EXPECT_EQ(t2->stale_steps, 3u);

  lk::ActuatorCommand c{9, true, false, true};
  n = lk::encode(c, b);
  auto c2 = lk::decode_actuator_command(std::span<const std::uint8_t>(b.data(), *n));
  ASSERT_TRUE(c2.has_value());
  EXPECT_TRUE(c2->gate_open);
  EXPECT_FALSE(c2->vibrator_on);
  EXPECT_TRUE(c2->dose_done);

  lk::ClockTick k{5, 100, lk::ClockAction::shutdown};
  n = lk::encode(k, b);
  auto k2 = lk::decode_clock_tick(std::span<const std::uint8_t>(b.data(), *n));
  ASSERT_TRUE(k2.has_value());
  EXPECT_EQ(k2->action, lk::ClockAction::shutdown);

  n = lk::encode(lk::Hello{}, b);
  EXPECT_EQ(lk::decode_hello(std::span<const std::uint8_t>(b.data(), *n))->protocol_version,
            lk::kProtocolVersion);
}

TEST(LinkFrames, EncodersRefuseShortBuffers) {
  std::array<std::uint8_t, 8> small{};
  EXPECT_EQ(lk::encode(lk::Telemetry{}, small).error(), Status::buffer_too_small);
  EXPECT_EQ(lk::encode(lk::SensorFrame{}, small).error(), Status::buffer_too_small);
}

TEST(LinkFrames, DecodersRejectWrongSizesNonFiniteValuesAndUnknownCodes) {
  std::array<std::uint8_t, 64> b{};
  lk::SensorFrame f;
  auto n = *lk::encode(f, b);
  auto span = [&](std::size_t len) { return std::span<const std::uint8_t>(b.data(), len); };
  EXPECT_TRUE(lk::decode_sensor_frame(span(n)).has_value());
  EXPECT_EQ(lk::decode_sensor_frame(span(n - 1)).error(), Status::malformed);
  EXPECT_EQ(lk::decode_sensor_frame(span(n + 1)).error(), Status::malformed);
  f.accel_m_s2 = std::numeric_limits<float>::quiet_NaN();
  n = *lk::encode(f, b);
  EXPECT_EQ(lk::decode_sensor_frame(span(n)).error(), Status::malformed);
  f.accel_m_s2 = 0.0f;
  f.flags = 0x80;  // reserved bit
  n = *lk::encode(f, b);
  EXPECT_EQ(lk::decode_sensor_frame(span(n)).error(), Status::malformed);

  lk::Telemetry t;
  n = *lk::encode(t, b);
  b[28] = 99;  // health code out of range
  EXPECT_EQ(lk::decode_telemetry(span(n)).error(), Status::malformed);
  lk::ActuatorCommand c;
  n = *lk::encode(c, b);
  b[4] = 2;  // gate must be 0 or 1
  EXPECT_EQ(lk::decode_actuator_command(span(n)).error(), Status::malformed);
  lk::ClockTick k;
  n = *lk::encode(k, b);
  b[8] = 7;
  EXPECT_EQ(lk::decode_clock_tick(span(n)).error(), Status::malformed);
}

TEST(LinkFrames, SequenceCountsCompareAcrossTheFourteenBitWrap) {
  EXPECT_TRUE(lk::seq_newer(1, 0));
  EXPECT_FALSE(lk::seq_newer(0, 0));      // duplicate
  EXPECT_FALSE(lk::seq_newer(4, 5));      // older (reordered)
  EXPECT_TRUE(lk::seq_newer(0, 0x3FFF));  // wrap
  EXPECT_TRUE(lk::seq_newer(3, 0x3FFE));
  EXPECT_FALSE(lk::seq_newer(0x3FFE, 3));
}
