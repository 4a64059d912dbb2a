// The flight side's shared per-tick code (flight_loop.hpp): configuration frames round-trip and
// refuse what is out of range; a configured loop answers a clock tick with telemetry, command
// and step-done, keeps its sensor frame for the tick, and counts garbage without trusting it.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "dosekit/flight/flight_loop.hpp"

namespace fl = dosekit::flight;
namespace lk = dosekit::flight::link;
using Bytes = std::vector<std::uint8_t>;

namespace {

template <class Frame>
Bytes packet(std::uint16_t apid, std::uint16_t seq, const Frame& f) {
  std::array<std::uint8_t, 64> payload{};
  const std::size_t n = *lk::encode(f, payload);
  fl::SpacePacketHeader h;
  h.type = fl::PacketType::tc;
  h.apid = apid;
  h.seq_count = seq;
  Bytes out(128);
  out.resize(*fl::encode_space_packet(h, std::span<const std::uint8_t>(payload.data(), n), out));
  return out;
}

const std::array<double, 3> kG = {1.0, 3.71, 9.81};
const std::array<double, 3> kRate = {0.0005, 0.001, 0.002};

fl::FlightLoopConfig config() {
  fl::FlightLoopConfig c;
  c.dose_mass_kg = 0.01;
  c.dose_timeout_s = 100;
  return c;
}

}  // namespace

TEST(FlightLoop, ConfigurationFramesRoundTripAndRefuseReservedBits) {
  fl::FlightConfigFrame f;
  f.config = config();
  f.config.close_lead_s = 0.03125;
  f.config.vibrator = false;
  f.config.load_frozen_ticks = 0;
  f.table_rows = 17;
  std::array<std::uint8_t, fl::kFlightConfigFrameSize> buf{};
  ASSERT_EQ(*fl::encode(f, buf), fl::kFlightConfigFrameSize);
  const auto d = fl::decode_flight_config(buf);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->config.dose_mass_kg, 0.01);
  EXPECT_EQ(d->config.close_lead_s, 0.03125);
  EXPECT_FALSE(d->config.vibrator);
  EXPECT_TRUE(d->config.lockstep);
  EXPECT_EQ(d->config.load_frozen_ticks, 0);
  EXPECT_EQ(d->table_rows, 17);
  auto bad = buf;
  bad[fl::kFlightConfigFrameSize - 2] |= 0x80;  // reserved flag bit
  EXPECT_FALSE(fl::decode_flight_config(bad).has_value());
  bad = buf;
  bad[fl::kFlightConfigFrameSize - 1] = 65;  // more rows than a FlowTable holds
  EXPECT_FALSE(fl::decode_flight_config(bad).has_value());
  EXPECT_FALSE(fl::decode_flight_config(std::span<const std::uint8_t>(buf.data(), 10)));

  fl::FlightTableChunk t;
  t.first = 56;
  t.count = 8;
  t.g_m_s2[7] = 9.80665;
  t.rate_kg_s[7] = 1.0 / 3.0;
  std::array<std::uint8_t, fl::kFlightTableChunkSize> tb{};
  ASSERT_EQ(*fl::encode(t, tb), fl::kFlightTableChunkSize);
  const auto td = fl::decode_flight_table_chunk(tb);
  ASSERT_TRUE(td.has_value());
  EXPECT_EQ(td->g_m_s2[7], 9.80665);
  EXPECT_EQ(td->rate_kg_s[7], 1.0 / 3.0);  // bit for bit: the table the host reads
  tb[0] = 57;                              // 57 + 8 rows > 64
  EXPECT_FALSE(fl::decode_flight_table_chunk(tb).has_value());
}

TEST(FlightLoop, ConfigureRefusesSettingsOutOfRange) {
  fl::FlightLoop<double> loop;
  auto ok = config();
  EXPECT_EQ(loop.configure(ok, kG, kRate), fl::Status::ok);
  auto c = ok;
  c.dose_mass_kg = 0;
  EXPECT_EQ(loop.configure(c, kG, kRate), fl::Status::invalid_parameter);
  c = ok;
  c.load_frozen_ticks = 1;
  EXPECT_EQ(loop.configure(c, kG, kRate), fl::Status::invalid_parameter);
  c = ok;
  c.max_time_step_s = 0.01;  // not more than one tick at 50 Hz
  EXPECT_EQ(loop.configure(c, kG, kRate), fl::Status::invalid_parameter);
  c = ok;
  c.invalid_close_ticks = 0;
  EXPECT_EQ(loop.configure(c, kG, kRate), fl::Status::invalid_parameter);
  const std::array<double, 3> descending = {9.81, 3.71, 1.0};
  EXPECT_EQ(loop.configure(ok, descending, kRate), fl::Status::invalid_parameter);
}

TEST(FlightLoop, AClockTickRunsOneStepAndAnswersInOrder) {
  fl::FlightLoop<double> loop;
  ASSERT_EQ(loop.configure(config(), kG, kRate), fl::Status::ok);
  fl::PacketOutbox out;
  lk::SensorFrame s;
  s.tick = 0;
  s.t_ms = 0;
  s.accel_m_s2 = 3.71f;
  s.load_kg = 0.0f;
  s.flags = lk::kAccelValid | lk::kLoadValid;
  EXPECT_TRUE(loop.on_packet(packet(lk::kApidSensor, 0, s), false, out));
  EXPECT_EQ(out.size(), 0u);  // lockstep: nothing until the clock
  EXPECT_TRUE(loop.on_packet(packet(lk::kApidClock, 0, lk::ClockTick{0, 0}), false, out));
  ASSERT_EQ(out.size(), 3u);
  const std::array<std::uint16_t, 3> want = {lk::kApidTelemetry, lk::kApidCommand,
                                             lk::kApidStepDone};
  for (std::size_t i = 0; i < 3; ++i) {
    const auto d = fl::decode_space_packet(out[i]);
    ASSERT_TRUE(d.has_value());
    EXPECT_EQ(d->header.apid, want[i]);
  }
  const auto tm = lk::decode_telemetry(fl::decode_space_packet(out[0])->payload);
  ASSERT_TRUE(tm.has_value());
  EXPECT_EQ(tm->frames_accepted, 1u);
  EXPECT_EQ(tm->flags & lk::kDataStale, 0);
  // Garbage and a replayed frame are counted, never used; a tick without a frame is stale.
  out.clear();
  Bytes garbage = packet(lk::kApidSensor, 1, s);
  garbage[8] ^= 0x40;
  EXPECT_TRUE(loop.on_packet(garbage, false, out));
  EXPECT_TRUE(loop.on_packet(packet(lk::kApidSensor, 0, s), false, out));
  loop.on_malformed_frame();
  EXPECT_TRUE(loop.on_packet(packet(lk::kApidClock, 1, lk::ClockTick{1, 20}), false, out));
  ASSERT_EQ(out.size(), 3u);
  const auto tm2 = lk::decode_telemetry(fl::decode_space_packet(out[0])->payload);
  EXPECT_EQ(tm2->packets_rejected, 3u);
  EXPECT_NE(tm2->flags & lk::kDataStale, 0);
  EXPECT_EQ(loop.counters().bad_crc, 1u);
  EXPECT_EQ(loop.counters().old_seq, 1u);
  EXPECT_EQ(loop.counters().malformed, 1u);
  out.clear();
  EXPECT_FALSE(loop.on_packet(
      packet(lk::kApidClock, 2, lk::ClockTick{2, 40, lk::ClockAction::shutdown}), false, out));
}
