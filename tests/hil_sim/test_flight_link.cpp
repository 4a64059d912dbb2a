// dosekit-flight as a black box on the loopback link: it links flightlib only, survives
// garbage, counts what it rejects, reports stale data, and shuts down cleanly. The test plays
// the bench with a real UDP socket; every wait is a bounded poll, never a sleep.
#include <gtest/gtest.h>

#include <array>
#include <fstream>
#include <memory>
#include <sstream>

#include "dosekit/flight/link_frames.hpp"
#include "dosekit/flight/space_packet.hpp"
#include "dosekit/hil/faults.hpp"
#include "dosekit/hil/flight_process.hpp"
#include "dosekit/hil/ground_table.hpp"
#include "dosekit/hil/udp.hpp"
#include "support/run_process.hpp"

namespace fl = dosekit::flight;
namespace lk = dosekit::flight::link;
using dosekit::hil::Bytes;
using dosekit::hil::FlightProcess;
using dosekit::hil::UdpSocket;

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

struct Bench {
  UdpSocket sock{0};
  std::uint16_t flight_port = 0;
  std::unique_ptr<FlightProcess> child;
  std::uint16_t clock_seq = 0;

  void start() {
    child = std::make_unique<FlightProcess>(
        DOSEKIT_FLIGHT_EXE,
        std::vector<std::string>{"--bench-port", std::to_string(sock.port()), "--table",
                                 dosekit::hil::GroundTable::shipped_path(), "--dose-mass", "0.01"},
        "");
    auto d = sock.receive(10000);
    ASSERT_TRUE(d.has_value()) << "no hello";
    auto p = fl::decode_space_packet(d->bytes);
    ASSERT_TRUE(p.has_value());
    ASSERT_EQ(p->header.apid, lk::kApidHello);
    flight_port = d->from_port;
  }
  void send(const Bytes& b) { sock.send_to(flight_port, b); }
  // Sends a clock tick and collects the answers up to its "step done".
  std::vector<lk::Telemetry> step(std::uint32_t tick) {
    send(
        packet(lk::kApidClock, clock_seq++, lk::ClockTick{tick, tick * 20, lk::ClockAction::step}));
    std::vector<lk::Telemetry> tms;
    for (int i = 0; i < 10; ++i) {
      auto d = sock.receive(5000);
      if (!d) break;
      auto p = fl::decode_space_packet(d->bytes);
      if (!p) continue;
      if (p->header.apid == lk::kApidTelemetry) tms.push_back(*lk::decode_telemetry(p->payload));
      if (p->header.apid == lk::kApidStepDone) break;
    }
    return tms;
  }
};

lk::SensorFrame frame(std::uint32_t tick, float mass) {
  lk::SensorFrame f;
  f.tick = tick;
  f.t_ms = tick * 20;
  f.accel_m_s2 = 9.81f;
  f.load_kg = mass;
  f.flags = lk::kAccelValid | lk::kLoadValid;
  return f;
}

}  // namespace

TEST(FlightLink, CMakeLinksDosekitFlightAgainstFlightlibOnly) {
  std::ifstream f(std::string(DOSEKIT_BINARY_DIR) + "/hil_sim/dosekit-flight.link.txt");
  ASSERT_TRUE(f.good());
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "dosekit::flight");
}

TEST(FlightLink, BinaryHasNoBenchCodeNoHeapAndNoExceptions) {
  const auto all = dosekit::test::run_process(std::string("nm -C ") + DOSEKIT_FLIGHT_EXE);
  ASSERT_EQ(all.exit_code, 0) << all.err;
  EXPECT_NE(all.out.find("dosekit::flight::"), std::string::npos);
  EXPECT_EQ(all.out.find("dosekit::hil::"), std::string::npos);
  EXPECT_EQ(all.out.find("dosekit::cli::"), std::string::npos);
  const auto und =
      dosekit::test::run_process(std::string("nm -C --undefined-only ") + DOSEKIT_FLIGHT_EXE);
  for (const char* sym : {"operator new", "malloc", "__cxa_throw", "__cxa_allocate_exception"}) {
    EXPECT_EQ(und.out.find(sym), std::string::npos) << sym;
  }
}

TEST(FlightLink, BadArgumentsExitWithTwoAndAMessage) {
  const auto r = dosekit::test::run_process(std::string(DOSEKIT_FLIGHT_EXE) + " --bench-port 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--bench-port"), std::string::npos);
  const auto t = dosekit::test::run_process(
      std::string(DOSEKIT_FLIGHT_EXE) + " --bench-port 9 --table /nonexistent.csv --dose-mass 1");
  EXPECT_EQ(t.exit_code, 2);
  EXPECT_NE(t.err.find("/nonexistent.csv"), std::string::npos);
}

TEST(FlightLink, GarbageIsCountedAndNeverTrusted) {
  Bench b;
  ASSERT_NO_FATAL_FAILURE(b.start());
  // 1. three random bytes
  b.send({0xDE, 0xAD, 0x01});
  // 2. a sensor frame with a flipped CRC bit
  Bytes bad = packet(lk::kApidSensor, 0, frame(0, 0.5f));
  bad.back() ^= 0x01;
  b.send(bad);
  // 3. an APID the flight side does not listen to
  b.send(packet(0x0AB, 0, frame(0, 0.5f)));
  // 4. an oversize datagram
  b.send(Bytes(3000, 0x55));
  // 5. a header whose length field claims more than arrived
  Bytes cut = packet(lk::kApidSensor, 1, frame(0, 0.5f));
  cut.resize(cut.size() - 4);
  b.send(cut);
  // 6. a valid frame (accepted), 7. its duplicate, 8. an older sequence count
  b.send(packet(lk::kApidSensor, 5, frame(1, 0.0f)));
  b.send(packet(lk::kApidSensor, 5, frame(1, 0.0f)));
  b.send(packet(lk::kApidSensor, 4, frame(1, 0.0f)));
  // 9. a frame whose payload has a reserved flag bit
  lk::SensorFrame weird = frame(1, 0.0f);
  weird.flags = 0xF0;
  b.send(packet(lk::kApidSensor, 6, weird));
  const auto tms = b.step(1);
  ASSERT_EQ(tms.size(), 1u);
  EXPECT_EQ(tms[0].frames_accepted, 1u);
  EXPECT_EQ(tms[0].packets_rejected, 8u);
  EXPECT_EQ(tms[0].tick, 1u);
  EXPECT_FALSE(b.child->exited());
  // The garbage frame's mass (0.5 kg) never reached the estimator.
  EXPECT_LT(tms[0].mass_kg, 0.01f);
}

TEST(FlightLink, StepsWithoutFreshFramesAreReportedStale) {
  Bench b;
  ASSERT_NO_FATAL_FAILURE(b.start());
  std::uint16_t seq = 0;
  for (std::uint32_t k = 0; k < 10; ++k) {
    b.send(packet(lk::kApidSensor, seq++, frame(k, 0.0f)));
    const auto tms = b.step(k);
    ASSERT_EQ(tms.size(), 1u);
    EXPECT_EQ(tms[0].flags & lk::kDataStale, 0);
  }
  lk::Telemetry last{};
  for (std::uint32_t k = 10; k < 20; ++k) {  // the sensor frames stop
    const auto tms = b.step(k);
    ASSERT_EQ(tms.size(), 1u);
    EXPECT_NE(tms[0].flags & lk::kDataStale, 0);
    last = tms[0];
  }
  EXPECT_EQ(last.stale_steps, 10u);
  EXPECT_EQ(last.health, lk::LinkHealth::stale);  // 10 ticks of 20 ms > stale_after 5 ticks
  b.send(packet(lk::kApidClock, b.clock_seq++, lk::ClockTick{20, 400, lk::ClockAction::shutdown}));
  ASSERT_TRUE(b.child->wait_for_exit(5000));
  EXPECT_EQ(b.child->exit_code(), 0);
}
