// The flight side's per-tick code of the HIL link, shared by the host process (dosekit-flight,
// UDP) and the Cortex-M7 image (dosekit-flight-m7, serial line): validate every received
// packet (CRC, header, APID, sequence count, payload ranges), hand sensor frames to the
// DoseEstimator, run the DoseController on the bench's clock ticks, and produce the telemetry,
// the actuator command and the step-done answer as encoded Space Packets in a PacketOutbox.
// The transport is the caller's: it passes each received packet in and puts each outbox packet
// on its wire, so the host and the image run the same code on the same bytes.
//
// Every status a flightlib call returns is acted on: the estimator's is counted by reason (its
// health carries the consequence), a controller error closes the gate, a frame that cannot be
// encoded is counted. A load-cell reading repeated bit for bit load_frozen_ticks times is frozen
// and handed to the estimator as invalid (stale). The controller runs on the control-step count
// (tick / rate), the estimator on the sensor frames' time stamps, so a stepped time stamp never
// reaches the dose timeout.
//
// Also the configuration a flight side without a command line (the image) receives before its
// first tick: a FlightConfigFrame and the flow table in FlightTableChunk packets (harness APIDs,
// never faulted). T = float or double (the estimator's types).
// Context: configure() at start-up; on_packet() from one task; no heap, no exceptions.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "dosekit/flight/dose_controller.hpp"
#include "dosekit/flight/dose_estimator.hpp"
#include "dosekit/flight/flow_table.hpp"
#include "dosekit/flight/frozen_reading.hpp"
#include "dosekit/flight/link_frames.hpp"
#include "dosekit/flight/space_packet.hpp"
#include "dosekit/flight/status.hpp"

namespace dosekit::flight {

/// The flight side's settings (dosekit-flight's command line; FlightConfigFrame on a serial
/// link). Wire and command-line values are double; configure() converts them to T once.
struct FlightLoopConfig {
  double dose_mass_kg = 0;                ///< > 0
  double rate_hz = 50;                    ///< control rate, > 0
  double close_lead_s = 0.02;             ///< controller's close anticipation (s), >= 0
  double mass_sigma_kg = 2e-4;            ///< load-cell 1-sigma (kg); 0 = the default 2e-4
  double jam_window_s = 1.0;              ///< estimator's jam window (s)
  double dose_timeout_s = 600;            ///< controller's dose timeout (s), > 0
  double max_time_step_s = 1;             ///< estimator: longest accepted time step (s), > 1 tick
  std::uint16_t invalid_close_ticks = 5;  ///< >= 1
  std::uint16_t load_frozen_ticks = 12;   ///< 0 = no frozen-reading check, else >= 2
  bool vibrator = true;
  bool lockstep = true;  ///< false: step on every sensor frame (realtime)
};

/// Counts of what the flight side did with its input (printed at exit, partly sent in TM).
struct FlightLoopCounters {
  std::uint32_t accepted = 0, rejected = 0, stale_steps = 0;
  std::uint32_t bad_crc = 0, malformed = 0, unknown_apid = 0, old_seq = 0, bad_payload = 0;
  std::uint32_t est_stale = 0, est_implausible = 0, est_other = 0, load_frozen = 0;
  std::uint32_t ctl_rejected = 0, ctl_holding_steps = 0, send_failed = 0;
};

/// Largest packet the flight side sends (telemetry is the longest frame).
inline constexpr std::size_t kMaxFlightPacketSize =
    kPrimaryHeaderSize +
    std::max({link::kTelemetrySize, link::kActuatorCommandSize, link::kClockTickSize,
              link::kHelloSize}) +
    kCrcSize;

/// The encoded packets one call produced, in the order they must go on the wire.
class PacketOutbox {
 public:
  static constexpr std::size_t kCapacity = 4;  ///< a step: telemetry, command, step-done
  void clear() noexcept { m_count = 0; }
  [[nodiscard]] std::size_t size() const noexcept { return m_count; }
  [[nodiscard]] std::span<const std::uint8_t> operator[](std::size_t i) const noexcept {
    return std::span<const std::uint8_t>(m_bytes[i].data(), m_sizes[i]);
  }
  /// A slot to encode into; commit(n) keeps its first n bytes. Full: an empty span.
  [[nodiscard]] std::span<std::uint8_t> slot() noexcept {
    return m_count < kCapacity ? std::span<std::uint8_t>(m_bytes[m_count])
                               : std::span<std::uint8_t>{};
  }
  void commit(std::size_t n) noexcept { m_sizes[m_count++] = n; }

 private:
  std::array<std::array<std::uint8_t, kMaxFlightPacketSize>, kCapacity> m_bytes{};
  std::array<std::size_t, kCapacity> m_sizes{};
  std::size_t m_count = 0;
};

template <class T>
class FlightLoop {
 public:
  /// Validates the settings and the table (g_m_s2 ascending, kg/s), configures the estimator,
  /// the controller and the frozen-reading check. Errors: invalid_parameter (a setting out of
  /// the range stated in FlightLoopConfig, a table FlowTable::configure rejects), or what the
  /// estimator / controller configure() return.
  [[nodiscard]] Status configure(const FlightLoopConfig& c, std::span<const double> table_g_m_s2,
                                 std::span<const double> table_rate_kg_s) noexcept;

  /// The hello packet (the bench learns the flight side is up).
  void hello(PacketOutbox& out) noexcept;
  /// One received packet (truncated: it did not fit the receive buffer). Returns false on an
  /// orderly shutdown request. Lockstep: a clock tick runs a step and answers with telemetry,
  /// command and step-done; a sensor frame is kept for the next step.
  [[nodiscard]] bool on_packet(std::span<const std::uint8_t> bytes, bool truncated,
                               PacketOutbox& out) noexcept;
  /// A frame the transport could not delimit or decode (serial framing): counted as malformed.
  void on_malformed_frame() noexcept { reject(m_c.malformed); }
  /// Realtime mode: nothing arrived for silent_s; report stale at the estimated time.
  void on_silence(double silent_s, PacketOutbox& out) noexcept;
  /// The transport could not send a packet of the outbox.
  void on_send_failed() noexcept { ++m_c.send_failed; }

  [[nodiscard]] const FlightLoopCounters& counters() const noexcept { return m_c; }
  [[nodiscard]] const DoseEstimate<T>& estimate() const noexcept { return m_est.estimate(); }
  [[nodiscard]] const FlightLoopConfig& config() const noexcept { return m_cfg; }

 private:
  bool reject(std::uint32_t& reason) noexcept {
    ++reason;
    ++m_c.rejected;
    return true;
  }
  void step(std::uint32_t tick, T t_s, PacketOutbox& out) noexcept;
  template <class Frame>
  void send(std::uint16_t apid, const Frame& f, PacketOutbox& out) noexcept;

  FlightLoopConfig m_cfg{};
  T m_rate_hz{};
  FlowTable<T> m_table;
  DoseEstimator<T> m_est;
  DoseController<T> m_ctl;
  FrozenReading<T> m_frozen;
  link::SensorFrame m_pending{};
  bool m_have_pending = false;
  bool m_have_seq = false;
  std::uint16_t m_last_seq = 0;
  bool m_stepped = false;
  T m_last_t{};      // time stamp of the last step (s)
  T m_last_ctl_t{};  // controller time of the last step (s)
  std::uint32_t m_last_tick = 0;
  std::array<std::uint16_t, 4> m_seq{};  // one sequence count per APID sent
  FlightLoopCounters m_c;
};

extern template class FlightLoop<float>;
extern template class FlightLoop<double>;

// ---- Configuration over the link (a flight side without a command line) ------------------

inline constexpr std::uint16_t kApidFlightConfig = 0x1F3;  ///< bench -> flight, FlightConfigFrame
inline constexpr std::uint16_t kApidFlightTable = 0x1F4;   ///< bench -> flight, FlightTableChunk

/// FlightLoopConfig plus the number of table rows that follow in FlightTableChunk packets.
struct FlightConfigFrame {
  FlightLoopConfig config{};
  std::uint8_t table_rows = 0;  ///< 2..kMaxTablePoints
};
/// 7 x f64, 2 x u16, flags u8 (bit 0 vibrator, bit 1 lockstep), rows u8.
inline constexpr std::size_t kFlightConfigFrameSize = 7 * 8 + 2 * 2 + 1 + 1;

/// Up to kRows consecutive table rows starting at row `first`.
struct FlightTableChunk {
  static constexpr std::size_t kRows = 8;
  std::uint8_t first = 0;
  std::uint8_t count = 0;  ///< 1..kRows; unused rows are sent as zeros
  std::array<double, kRows> g_m_s2{};
  std::array<double, kRows> rate_kg_s{};
};
inline constexpr std::size_t kFlightTableChunkSize = 2 + FlightTableChunk::kRows * 16;

[[nodiscard]] Result<std::size_t> encode(const FlightConfigFrame& f,
                                         std::span<std::uint8_t> out) noexcept;
[[nodiscard]] Result<std::size_t> encode(const FlightTableChunk& f,
                                         std::span<std::uint8_t> out) noexcept;
/// Exactly the frame's size, else malformed; reserved flag bits, a row count outside
/// 2..kMaxTablePoints, or a chunk outside the table (count 0 or > kRows, first + count > 64):
/// malformed. Values are range-checked by FlightLoop::configure.
[[nodiscard]] Result<FlightConfigFrame> decode_flight_config(
    std::span<const std::uint8_t> in) noexcept;
[[nodiscard]] Result<FlightTableChunk> decode_flight_table_chunk(
    std::span<const std::uint8_t> in) noexcept;

}  // namespace dosekit::flight
