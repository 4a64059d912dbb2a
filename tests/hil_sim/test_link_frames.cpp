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

TEST(LinkFrames, TelemetryEncodesToTheGoldenBytesWithTheTimeFaultCountersLast) {
  // Written by hand from the layout (big-endian u32, IEEE binary32), not by the encoder: the
  // first 42 octets are the layout before the time-fault counters, which follow at 42..57.
  lk::Telemetry t;
  t.tick = 0x01020304U;
  t.t_ms = 0x0A0B0C0DU;
  t.flow_kg_s = 1.0f;              // 0x3F800000
  t.flow_sigma_kg_s = -2.0f;       // 0xC0000000
  t.mass_kg = 0.5f;                // 0x3F000000
  t.time_to_dose_s = 2.0f;         // 0x40000000
  t.time_to_dose_sigma_s = 0.25f;  // 0x3E800000
  t.health = lk::LinkHealth::jammed;
  t.flags = lk::kTtdValid | lk::kDoseDone;
  t.frames_accepted = 0x11121314U;
  t.packets_rejected = 0x21222324U;
  t.stale_steps = 0x31323334U;
  t.time_invalid = 0x41424344U;
  t.time_backwards = 0x51525354U;
  t.time_jumps = 0x61626364U;
  t.time_rebases = 0x71727374U;
  std::array<std::uint8_t, lk::kTelemetrySize> b{};
  ASSERT_EQ(lk::encode(t, b).value(), lk::kTelemetrySize);
  const std::array<std::uint8_t, 58> want = {
      0x01, 0x02, 0x03, 0x04, 0x0A, 0x0B, 0x0C, 0x0D, 0x3F, 0x80, 0x00, 0x00, 0xC0, 0x00, 0x00,
      0x00, 0x3F, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x00, 0x3E, 0x80, 0x00, 0x00, 0x02, 0x05,
      0x11, 0x12, 0x13, 0x14, 0x21, 0x22, 0x23, 0x24, 0x31, 0x32, 0x33, 0x34, 0x41, 0x42, 0x43,
      0x44, 0x51, 0x52, 0x53, 0x54, 0x61, 0x62, 0x63, 0x64, 0x71, 0x72, 0x73, 0x74};
  EXPECT_EQ(b, want);
  const auto t2 = lk::decode_telemetry(want);
  ASSERT_TRUE(t2.has_value());
  EXPECT_EQ(t2->stale_steps, 0x31323334U);
  EXPECT_EQ(t2->time_invalid, 0x41424344U);
  EXPECT_EQ(t2->time_backwards, 0x51525354U);
  EXPECT_EQ(t2->time_jumps, 0x61626364U);
  EXPECT_EQ(t2->time_rebases, 0x71727374U);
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
  t.time_invalid = 1;
  t.time_backwards = 2;
  t.time_jumps = 4;
  t.time_rebases = 5;
  auto n = lk::encode(t, b);
  ASSERT_EQ(n.value(), lk::kTelemetrySize);
  auto t2 = lk::decode_telemetry(std::span<const std::uint8_t>(b.data(), *n));
  ASSERT_TRUE(t2.has_value());
  EXPECT_EQ(t2->tick, 77u);
  EXPECT_EQ(t2->flow_kg_s, 1.25e-3f);
  EXPECT_EQ(t2->health, lk::LinkHealth::jammed);
  EXPECT_EQ(t2->packets_rejected, 7u);
  EXPECT_EQ(t2->stale_steps, 3u);
  EXPECT_EQ(t2->time_invalid, 1u);
  EXPECT_EQ(t2->time_backwards, 2u);
  EXPECT_EQ(t2->time_jumps, 4u);
  EXPECT_EQ(t2->time_rebases, 5u);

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
