// HIL link payloads: big-endian field packing (see link_frames.hpp for the layouts).
#include "dosekit/flight/link_frames.hpp"

#include "dosekit/flight/assert.hpp"

#include <bit>
#include <cmath>

namespace dosekit::flight::link {
namespace {

// A cursor over a caller buffer; the callers check the total size first, so no bounds
// failures can happen inside.
class Writer {
 public:
  explicit Writer(std::span<std::uint8_t> out) noexcept : m_out(out) {}
  void u8(std::uint8_t v) noexcept { m_out[m_pos++] = v; }
  void u16(std::uint16_t v) noexcept {
    u8(static_cast<std::uint8_t>(v >> 8));
    u8(static_cast<std::uint8_t>(v & 0xFFu));
  }
  void u32(std::uint32_t v) noexcept {
    u16(static_cast<std::uint16_t>(v >> 16));
    u16(static_cast<std::uint16_t>(v & 0xFFFFu));
  }
  void f32(float v) noexcept { u32(std::bit_cast<std::uint32_t>(v)); }
  [[nodiscard]] std::size_t size() const noexcept { return m_pos; }

 private:
  std::span<std::uint8_t> m_out;
  std::size_t m_pos = 0;
};

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) noexcept : m_in(in) {}
  std::uint8_t u8() noexcept { return m_in[m_pos++]; }
  std::uint16_t u16() noexcept {
    const auto hi = static_cast<unsigned>(u8());
    const auto lo = static_cast<unsigned>(u8());
    return static_cast<std::uint16_t>((hi << 8) | lo);
  }
  std::uint32_t u32() noexcept {
    const auto hi = static_cast<std::uint32_t>(u16());
    const auto lo = static_cast<std::uint32_t>(u16());
    return (hi << 16) | lo;
  }
  float f32() noexcept { return std::bit_cast<float>(u32()); }

 private:
  std::span<const std::uint8_t> m_in;
  std::size_t m_pos = 0;
};

[[nodiscard]] bool finite(float v) noexcept {
  return std::isfinite(v);
}

}  // namespace

const char* to_string(LinkHealth h) noexcept {
  switch (h) {
    case LinkHealth::nominal:
      return "nominal";
    case LinkHealth::slow:
      return "slow";
    case LinkHealth::jammed:
      return "jammed";
    case LinkHealth::resumed:
      return "resumed";
    case LinkHealth::stale:
      return "stale";
    case LinkHealth::implausible:
      return "implausible";
    case LinkHealth::unknown:
      return "unknown";
  }
  return "unknown";
}

Result<std::size_t> encode(const SensorFrame& f, std::span<std::uint8_t> out) noexcept {
  if (out.size() < kSensorFrameSize) return fail(Status::buffer_too_small);
  Writer w(out);
  w.u32(f.tick);
  w.u32(f.t_ms);
  w.f32(f.accel_m_s2);
  w.f32(f.load_kg);
  w.u8(f.flags);
  DOSEKIT_ASSERT(w.size() == kSensorFrameSize);  // the layout and its size constant agree
  return w.size();
}

Result<std::size_t> encode(const ClockTick& f, std::span<std::uint8_t> out) noexcept {
  if (out.size() < kClockTickSize) return fail(Status::buffer_too_small);
  Writer w(out);
  w.u32(f.tick);
  w.u32(f.t_ms);
  w.u8(static_cast<std::uint8_t>(f.action));
  DOSEKIT_ASSERT(w.size() == kClockTickSize);  // the layout and its size constant agree
  return w.size();
}

Result<std::size_t> encode(const Telemetry& f, std::span<std::uint8_t> out) noexcept {
  if (out.size() < kTelemetrySize) return fail(Status::buffer_too_small);
  Writer w(out);
  w.u32(f.tick);
  w.u32(f.t_ms);
  w.f32(f.flow_kg_s);
  w.f32(f.flow_sigma_kg_s);
  w.f32(f.mass_kg);
  w.f32(f.time_to_dose_s);
  w.f32(f.time_to_dose_sigma_s);
  w.u8(static_cast<std::uint8_t>(f.health));
  w.u8(f.flags);
  w.u32(f.frames_accepted);
  w.u32(f.packets_rejected);
  w.u32(f.stale_steps);
  w.u32(f.time_invalid);
  w.u32(f.time_backwards);
  w.u32(f.time_jumps);
  w.u32(f.time_rebases);
  DOSEKIT_ASSERT(w.size() == kTelemetrySize);  // the layout and its size constant agree
  return w.size();
}

Result<std::size_t> encode(const ActuatorCommand& f, std::span<std::uint8_t> out) noexcept {
  if (out.size() < kActuatorCommandSize) return fail(Status::buffer_too_small);
  Writer w(out);
  w.u32(f.tick);
  w.u8(f.gate_open ? 1 : 0);
  w.u8(f.vibrator_on ? 1 : 0);
  w.u8(f.dose_done ? 1 : 0);
  DOSEKIT_ASSERT(w.size() == kActuatorCommandSize);  // the layout and its size constant agree
  return w.size();
}

Result<std::size_t> encode(const Hello& f, std::span<std::uint8_t> out) noexcept {
  if (out.size() < kHelloSize) return fail(Status::buffer_too_small);
  Writer w(out);
  w.u16(f.protocol_version);
  DOSEKIT_ASSERT(w.size() == kHelloSize);  // the layout and its size constant agree
  return w.size();
}

Result<SensorFrame> decode_sensor_frame(std::span<const std::uint8_t> in) noexcept {
  if (in.size() != kSensorFrameSize) return fail(Status::malformed);
  Reader r(in);
  SensorFrame f;
  f.tick = r.u32();
  f.t_ms = r.u32();
  f.accel_m_s2 = r.f32();
  f.load_kg = r.f32();
  f.flags = r.u8();
  constexpr std::uint8_t known = kAccelValid | kLoadValid | kGateOpen | kVibratorOn;
  if ((f.flags & ~known) != 0 || !finite(f.accel_m_s2) || !finite(f.load_kg)) {
    return fail(Status::malformed);
  }
  return f;
}

Result<ClockTick> decode_clock_tick(std::span<const std::uint8_t> in) noexcept {
  if (in.size() != kClockTickSize) return fail(Status::malformed);
  Reader r(in);
  ClockTick f;
  f.tick = r.u32();
  f.t_ms = r.u32();
  const std::uint8_t action = r.u8();
  if (action > static_cast<std::uint8_t>(ClockAction::shutdown)) return fail(Status::malformed);
  f.action = static_cast<ClockAction>(action);
  return f;
}

Result<Telemetry> decode_telemetry(std::span<const std::uint8_t> in) noexcept {
  if (in.size() != kTelemetrySize) return fail(Status::malformed);
  Reader r(in);
  Telemetry f;
  f.tick = r.u32();
  f.t_ms = r.u32();
  f.flow_kg_s = r.f32();
  f.flow_sigma_kg_s = r.f32();
  f.mass_kg = r.f32();
  f.time_to_dose_s = r.f32();
  f.time_to_dose_sigma_s = r.f32();
  const std::uint8_t health = r.u8();
  f.flags = r.u8();
  f.frames_accepted = r.u32();
  f.packets_rejected = r.u32();
  f.stale_steps = r.u32();
  f.time_invalid = r.u32();
  f.time_backwards = r.u32();
  f.time_jumps = r.u32();
  f.time_rebases = r.u32();
  constexpr std::uint8_t known = kTtdValid | kDataStale | kDoseDone;
  if (health > static_cast<std::uint8_t>(LinkHealth::unknown) || (f.flags & ~known) != 0 ||
      !finite(f.flow_kg_s) || !finite(f.flow_sigma_kg_s) || !finite(f.mass_kg) ||
      !finite(f.time_to_dose_s) || !finite(f.time_to_dose_sigma_s)) {
    return fail(Status::malformed);
  }
  f.health = static_cast<LinkHealth>(health);
  return f;
}

Result<ActuatorCommand> decode_actuator_command(std::span<const std::uint8_t> in) noexcept {
  if (in.size() != kActuatorCommandSize) return fail(Status::malformed);
  Reader r(in);
  ActuatorCommand f;
  f.tick = r.u32();
  const std::uint8_t gate = r.u8();
  const std::uint8_t vib = r.u8();
  const std::uint8_t done = r.u8();
  if (gate > 1 || vib > 1 || done > 1) return fail(Status::malformed);
  f.gate_open = gate == 1;
  f.vibrator_on = vib == 1;
  f.dose_done = done == 1;
  return f;
}

Result<Hello> decode_hello(std::span<const std::uint8_t> in) noexcept {
  if (in.size() != kHelloSize) return fail(Status::malformed);
  Reader r(in);
  Hello f;
  f.protocol_version = r.u16();
  return f;
}

}  // namespace dosekit::flight::link
