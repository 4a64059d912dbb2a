// Payload layouts of the HIL link (hil_sim bench <-> dosekit-flight): sensor frames in,
// estimator telemetry and actuator commands out, plus the bench's lockstep clock. Each
// payload travels inside a CCSDS Space Packet (space_packet.hpp); this file only fixes the
// bytes after the primary header: big-endian integers, IEEE-754 binary32 reals, fixed sizes.
// Context: any (pure functions on caller buffers; no heap, no exceptions, no state).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "dosekit/flight/status.hpp"

namespace dosekit::flight::link {

/// APIDs of the link (11-bit). Data APIDs carry sensor data and commands and may be hit by
/// injected faults; the clock/hello APIDs are the bench harness's own lockstep signalling.
inline constexpr std::uint16_t kApidSensor = 0x100;     ///< bench -> flight, SensorFrame
inline constexpr std::uint16_t kApidTelemetry = 0x101;  ///< flight -> bench, Telemetry
inline constexpr std::uint16_t kApidCommand = 0x102;    ///< flight -> bench, ActuatorCommand
inline constexpr std::uint16_t kApidClock = 0x1F0;      ///< bench -> flight, ClockTick
inline constexpr std::uint16_t kApidHello = 0x1F1;      ///< flight -> bench, Hello
inline constexpr std::uint16_t kApidStepDone = 0x1F2;   ///< flight -> bench, ClockTick echoed
                                                        ///< after that step's TM and command

inline constexpr std::uint16_t kProtocolVersion = 1;

/// Bits of SensorFrame::flags.
inline constexpr std::uint8_t kAccelValid = 0x01;
inline constexpr std::uint8_t kLoadValid = 0x02;
inline constexpr std::uint8_t kGateOpen = 0x04;    ///< gate position feedback
inline constexpr std::uint8_t kVibratorOn = 0x08;  ///< vibrator state feedback

/// One sample of the station's sensors, taken at t_ms.
struct SensorFrame {
  std::uint32_t tick = 0;   ///< bench tick number of the sample
  std::uint32_t t_ms = 0;   ///< sample time since the start of the run (ms)
  float accel_m_s2 = 0.0f;  ///< accelerometer along the hopper axis (m/s^2)
  float load_kg = 0.0f;     ///< load cell: delivered mass (kg)
  std::uint8_t flags = 0;   ///< kAccelValid | kLoadValid | kGateOpen | kVibratorOn
};
inline constexpr std::size_t kSensorFrameSize = 17;

/// Lockstep clock: "tick `tick` at t_ms is over, run your control step and answer".
enum class ClockAction : std::uint8_t { step = 0, shutdown = 1 };
struct ClockTick {
  std::uint32_t tick = 0;
  std::uint32_t t_ms = 0;  ///< (ms)
  ClockAction action = ClockAction::step;
};
inline constexpr std::size_t kClockTickSize = 9;

/// Estimator health as sent on the link (decoupled from the estimator's own enum).
enum class LinkHealth : std::uint8_t {
  nominal = 0,
  slow = 1,         ///< low-gravity slow flow
  jammed = 2,       ///< flow stopped while the gate is open
  resumed = 3,      ///< flow resumed after a jam
  stale = 4,        ///< no fresh sensor data
  implausible = 5,  ///< sensor data failed plausibility
  unknown = 6,      ///< estimator not (yet) able to tell
};
[[nodiscard]] const char* to_string(LinkHealth h) noexcept;

/// Bits of Telemetry::flags.
inline constexpr std::uint8_t kTtdValid = 0x01;   ///< time_to_dose_s is meaningful
inline constexpr std::uint8_t kDataStale = 0x02;  ///< no fresh sensor frame at this step
inline constexpr std::uint8_t kDoseDone = 0x04;   ///< controller has closed the gate at dose

/// Estimator telemetry of one control step.
struct Telemetry {
  std::uint32_t tick = 0;
  std::uint32_t t_ms = 0;             ///< (ms)
  float flow_kg_s = 0.0f;             ///< estimated mass flow (kg/s)
  float flow_sigma_kg_s = 0.0f;       ///< its 1-sigma (kg/s)
  float mass_kg = 0.0f;               ///< estimated delivered mass (kg)
  float time_to_dose_s = 0.0f;        ///< predicted time to reach the dose (s)
  float time_to_dose_sigma_s = 0.0f;  ///< its 1-sigma (s)
  LinkHealth health = LinkHealth::unknown;
  std::uint8_t flags = 0;              ///< kTtdValid | kDataStale | kDoseDone
  std::uint32_t frames_accepted = 0;   ///< sensor frames used so far
  std::uint32_t packets_rejected = 0;  ///< datagrams rejected so far (CRC, header, APID, old seq)
  std::uint32_t stale_steps = 0;       ///< control steps that had no fresh frame
  // The estimator's time-fault counters since configure (DoseEstimate: each rejected sample
  // counts once). Appended after the first 42 octets: a reader of the older 42-octet layout
  // finds every earlier field where it was.
  std::uint32_t time_invalid = 0;    ///< samples rejected: time not finite
  std::uint32_t time_backwards = 0;  ///< samples rejected: time not after the last accepted
  std::uint32_t time_jumps = 0;      ///< samples rejected: more than max_time_step_s ahead
  std::uint32_t time_rebases = 0;    ///< time base re-initialised after a clock step
};
inline constexpr std::size_t kTelemetrySize = 58;

/// Actuator command of one control step (state, not edge: repeated every step).
struct ActuatorCommand {
  std::uint32_t tick = 0;
  bool gate_open = false;
  bool vibrator_on = false;
  bool dose_done = false;
};
inline constexpr std::size_t kActuatorCommandSize = 7;

struct Hello {
  std::uint16_t protocol_version = kProtocolVersion;
};
inline constexpr std::size_t kHelloSize = 2;

/// Encoders write exactly k...Size bytes and return that count, or buffer_too_small.
[[nodiscard]] Result<std::size_t> encode(const SensorFrame& f,
                                         std::span<std::uint8_t> out) noexcept;
[[nodiscard]] Result<std::size_t> encode(const ClockTick& f, std::span<std::uint8_t> out) noexcept;
[[nodiscard]] Result<std::size_t> encode(const Telemetry& f, std::span<std::uint8_t> out) noexcept;
[[nodiscard]] Result<std::size_t> encode(const ActuatorCommand& f,
                                         std::span<std::uint8_t> out) noexcept;
[[nodiscard]] Result<std::size_t> encode(const Hello& f, std::span<std::uint8_t> out) noexcept;

/// Decoders need exactly the payload size (malformed otherwise) and reject values outside
/// their fields' ranges (non-finite reals, unknown enum codes, reserved flag bits): malformed.
[[nodiscard]] Result<SensorFrame> decode_sensor_frame(std::span<const std::uint8_t> in) noexcept;
[[nodiscard]] Result<ClockTick> decode_clock_tick(std::span<const std::uint8_t> in) noexcept;
[[nodiscard]] Result<Telemetry> decode_telemetry(std::span<const std::uint8_t> in) noexcept;
[[nodiscard]] Result<ActuatorCommand> decode_actuator_command(
    std::span<const std::uint8_t> in) noexcept;
[[nodiscard]] Result<Hello> decode_hello(std::span<const std::uint8_t> in) noexcept;

/// 14-bit CCSDS sequence counts: true if `seq` is newer than `last` (within half the ring).
[[nodiscard]] constexpr bool seq_newer(std::uint16_t seq, std::uint16_t last) noexcept {
  const auto diff = static_cast<std::uint16_t>((seq - last) & 0x3FFFu);
  return diff != 0 && diff < 0x2000u;
}

}  // namespace dosekit::flight::link
