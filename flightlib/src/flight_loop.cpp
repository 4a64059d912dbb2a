// The flight side's per-tick code and its configuration frames (see flight_loop.hpp).
#include "dosekit/flight/flight_loop.hpp"

#include <cmath>

namespace dosekit::flight {
namespace {

namespace lk = dosekit::flight::link;

lk::LinkHealth to_link(DoseHealth h) noexcept {
  switch (h) {
    case DoseHealth::nominal:
      return lk::LinkHealth::nominal;
    case DoseHealth::slow:
      return lk::LinkHealth::slow;
    case DoseHealth::jammed:
      return lk::LinkHealth::jammed;
    case DoseHealth::resumed:
      return lk::LinkHealth::resumed;
    case DoseHealth::stale:
      return lk::LinkHealth::stale;
    case DoseHealth::implausible:
      return lk::LinkHealth::implausible;
    case DoseHealth::not_started:
      return lk::LinkHealth::unknown;
    case DoseHealth::time_fault:  // the link has no own code: the data was not usable
      return lk::LinkHealth::stale;
  }
  return lk::LinkHealth::unknown;
}

std::size_t seq_slot(std::uint16_t apid) noexcept {
  switch (apid) {
    case lk::kApidTelemetry:
      return 0;
    case lk::kApidCommand:
      return 1;
    case lk::kApidHello:
      return 2;
    default:
      return 3;
  }
}

bool finite_at_least(double v, double lo) noexcept {
  return std::isfinite(v) && v >= lo;
}

}  // namespace

template <class T>
Status FlightLoop<T>::configure(const FlightLoopConfig& o, std::span<const double> table_g_m_s2,
                                std::span<const double> table_rate_kg_s) noexcept {
  m_cfg = o;
  if (!(finite_at_least(o.dose_mass_kg, 0) && o.dose_mass_kg > 0) ||
      !(finite_at_least(o.rate_hz, 0) && o.rate_hz > 0) || !finite_at_least(o.close_lead_s, 0) ||
      !finite_at_least(o.mass_sigma_kg, 0) || !finite_at_least(o.jam_window_s, 0) ||
      !(finite_at_least(o.dose_timeout_s, 0) && o.dose_timeout_s > 0) ||
      !finite_at_least(o.max_time_step_s, 0) || !(o.max_time_step_s * o.rate_hz > 1) ||
      o.invalid_close_ticks < 1 || o.load_frozen_ticks == 1) {
    return Status::invalid_parameter;
  }
  if (m_table.configure(table_g_m_s2, table_rate_kg_s) != Status::ok) {
    return Status::invalid_parameter;
  }
  auto prior = FlowPrior<T>::table(m_table.view());
  if (!prior) return prior.error();
  m_rate_hz = static_cast<T>(o.rate_hz);
  DoseConfig<T> c;
  c.prior = *prior;
  c.target_mass_kg = static_cast<T>(o.dose_mass_kg);
  c.mass_sigma_kg = o.mass_sigma_kg > 0 ? static_cast<T>(o.mass_sigma_kg) : T(2e-4);
  // Process noise derived from the bench (docs/estimator.md, "Noise model of the bench"):
  // the plant's flow at a given g is constant (hil_sim/src/plant.cpp: flow_scale x table(g),
  // no fluctuation term), so the flow and the correction get only floors, and the one
  // process noise left is the accelerometer's through the prior (hil_sim/src/sensors.cpp:
  // 0.02 m/s^2 white; its 0.005 m/s^2 LSB adds 0.3 %, the 0.01 m/s^2 bias goes into c).
  c.accel_sigma_m_s2 = T(0.02);
  c.flow_noise_rel = T(0.001);
  c.correction_noise = T(3e-4);
  // The jam test tuned to the bench's signal to noise (docs/estimator.md, Monte Carlo): a
  // tolerance of 0.35 reaches a stop's signature sooner than 0.2 at 1-2 g/s, and a deviation
  // kept 3 ticks (not 10) re-seats the mass, so that a stop at 10-50 g/s, which the spike gate
  // rejects, reaches the test every 3 ticks.
  c.jam_flow_tolerance = T(0.35);
  c.spike_reseat_ticks = 3;
  c.tick_s = T(1) / m_rate_hz;
  c.jam_window_s = static_cast<T>(o.jam_window_s);
  // Five ticks without data = stale (a lost packet or two is not).
  c.stale_after_s = T(5) * c.tick_s;
  c.max_time_step_s = static_cast<T>(o.max_time_step_s);
  if (const auto s = m_est.configure(c); s != Status::ok) return s;
  typename DoseController<T>::Config cc;
  cc.dose_mass_kg = static_cast<T>(o.dose_mass_kg);
  cc.close_lead_s = static_cast<T>(o.close_lead_s);
  cc.use_vibrator = o.vibrator;
  cc.invalid_close_ticks = o.invalid_close_ticks;
  cc.dose_timeout_s = static_cast<T>(o.dose_timeout_s);
  if (o.load_frozen_ticks > 0) {
    if (const auto s = m_frozen.configure(o.load_frozen_ticks); s != Status::ok) return s;
  }
  return m_ctl.configure(cc);
}

template <class T>
void FlightLoop<T>::hello(PacketOutbox& out) noexcept {
  send(lk::kApidHello, lk::Hello{}, out);
}

template <class T>
bool FlightLoop<T>::on_packet(std::span<const std::uint8_t> bytes, bool truncated,
                              PacketOutbox& out) noexcept {
  if (truncated) return reject(m_c.malformed);
  static constexpr std::array<std::uint16_t, 2> accepted{lk::kApidSensor, lk::kApidClock};
  auto d = decode_space_packet(bytes, accepted);
  if (!d) {
    switch (d.error()) {
      case Status::bad_crc:
        return reject(m_c.bad_crc);
      case Status::unknown_apid:
        return reject(m_c.unknown_apid);
      default:
        return reject(m_c.malformed);
    }
  }
  if (d->header.apid == lk::kApidClock) {
    auto c = lk::decode_clock_tick(d->payload);
    if (!c) return reject(m_c.bad_payload);
    if (c->action == lk::ClockAction::shutdown) return false;
    step(c->tick, static_cast<T>(c->t_ms) / T(1000), out);
    send(lk::kApidStepDone, *c, out);
    return true;
  }
  // Sensor frame: newer sequence count than the last accepted one, or it is a duplicate or
  // was overtaken (reordered) and its data is older than what we already have.
  if (m_have_seq && !lk::seq_newer(d->header.seq_count, m_last_seq)) return reject(m_c.old_seq);
  auto f = lk::decode_sensor_frame(d->payload);
  if (!f) return reject(m_c.bad_payload);
  m_have_seq = true;
  m_last_seq = d->header.seq_count;
  ++m_c.accepted;
  m_pending = *f;
  m_have_pending = true;
  if (!m_cfg.lockstep) step(f->tick, static_cast<T>(f->t_ms) / T(1000), out);
  return true;
}

template <class T>
void FlightLoop<T>::on_silence(double silent_s, PacketOutbox& out) noexcept {
  if (!m_stepped) return;
  const T t = m_last_t + static_cast<T>(silent_s);
  const auto ticks = static_cast<std::uint32_t>(std::lround(silent_s * m_cfg.rate_hz));
  step(m_last_tick + ticks, t, out);
}

template <class T>
void FlightLoop<T>::step(std::uint32_t tick, T t_s, PacketOutbox& out) noexcept {
  DoseSample<T> s;
  s.gate_open = m_ctl.last().gate_open;  // commanded during the interval that ends now
  s.vibrator_on = m_ctl.last().vibrator_on;
  bool stale = false;
  if (m_have_pending) {
    s.t_s = static_cast<T>(m_pending.t_ms) / T(1000);
    s.accel_m_s2 = static_cast<T>(m_pending.accel_m_s2);
    s.mass_kg = static_cast<T>(m_pending.load_kg);
    s.accel_valid = (m_pending.flags & lk::kAccelValid) != 0;
    s.mass_valid = (m_pending.flags & lk::kLoadValid) != 0;
    m_have_pending = false;
    if (s.mass_valid && m_frozen.frozen(s.mass_kg)) {
      s.mass_valid = false;  // a held reading is no data: the estimator goes stale on it
      ++m_c.load_frozen;
    }
  } else {
    s.t_s = t_s;
    s.accel_valid = false;
    s.mass_valid = false;
    stale = true;
    ++m_c.stale_steps;
  }
  // stale_input / implausible_input: the sample (or part of it) was not used; the health
  // says what that means for the estimate. Anything else cannot be trusted at all.
  const Status est_status = m_est.update(s);
  bool est_ok = true;
  switch (est_status) {
    case Status::ok:
      break;
    case Status::stale_input:
      ++m_c.est_stale;
      break;
    case Status::implausible_input:
      ++m_c.est_implausible;
      break;
    default:
      ++m_c.est_other;
      est_ok = false;
      break;
  }
  const auto& e = m_est.estimate();
  const bool usable = est_ok && e.health != DoseHealth::stale &&
                      e.health != DoseHealth::implausible && e.health != DoseHealth::not_started &&
                      e.health != DoseHealth::time_fault;
  typename DoseController<T>::Input in;
  // The controller's clock is the step count (monotonic whatever the time stamps do).
  in.t_s = static_cast<T>(tick) / m_rate_hz;
  if (m_stepped && in.t_s < m_last_ctl_t) in.t_s = m_last_ctl_t;
  in.delivered_mass_kg = e.mass_kg;
  in.flow_kg_s = e.flow_kg_s;
  in.estimate_valid = usable;
  in.jammed = e.health == DoseHealth::jammed;
  auto cmd = m_ctl.update(in);
  DoseCommand c{};  // a rejected step closes the gate (DoseCommand{} is all closed)
  if (cmd) {
    c = *cmd;
  } else {
    ++m_c.ctl_rejected;
  }
  if (c.holding) ++m_c.ctl_holding_steps;
  m_stepped = true;
  m_last_t = t_s;
  m_last_ctl_t = in.t_s;
  m_last_tick = tick;

  lk::Telemetry tm;
  tm.tick = tick;
  tm.t_ms = static_cast<std::uint32_t>(std::lround(static_cast<double>(t_s) * 1000.0));
  tm.flow_kg_s = static_cast<float>(e.flow_kg_s);
  tm.flow_sigma_kg_s = static_cast<float>(e.flow_sd_kg_s);
  tm.mass_kg = static_cast<float>(e.mass_kg);
  tm.time_to_dose_s = e.t_done_valid ? static_cast<float>(e.t_done_s - t_s) : 0.0f;
  tm.time_to_dose_sigma_s = e.t_done_valid ? static_cast<float>(e.t_done_sd_s) : 0.0f;
  tm.health = to_link(e.health);
  tm.flags = static_cast<std::uint8_t>((e.t_done_valid ? lk::kTtdValid : 0) |
                                       (stale ? lk::kDataStale : 0) | (c.done ? lk::kDoseDone : 0));
  tm.frames_accepted = m_c.accepted;
  tm.packets_rejected = m_c.rejected;
  tm.stale_steps = m_c.stale_steps;
  tm.time_invalid = e.time_invalid;
  tm.time_backwards = e.time_backwards;
  tm.time_jumps = e.time_jumps;
  tm.time_rebases = e.time_rebases;
  send(lk::kApidTelemetry, tm, out);
  lk::ActuatorCommand ac;
  ac.tick = tick;
  ac.gate_open = c.gate_open;
  ac.vibrator_on = c.vibrator_on;
  ac.dose_done = c.done;
  send(lk::kApidCommand, ac, out);
}

template <class T>
template <class Frame>
void FlightLoop<T>::send(std::uint16_t apid, const Frame& f, PacketOutbox& out) noexcept {
  std::array<std::uint8_t, kMaxFlightPacketSize> payload{};
  const auto n = lk::encode(f, payload);
  const std::span<std::uint8_t> slot = out.slot();
  if (!n || slot.empty()) {
    ++m_c.send_failed;
    return;
  }
  SpacePacketHeader h;
  h.type = PacketType::tm;
  h.apid = apid;
  h.seq_count = static_cast<std::uint16_t>(m_seq[seq_slot(apid)]++ & kMaxSeqCount);
  const auto m = encode_space_packet(h, std::span<const std::uint8_t>(payload.data(), *n), slot);
  if (!m) {
    ++m_c.send_failed;
    return;
  }
  out.commit(*m);
}

template class FlightLoop<float>;
template class FlightLoop<double>;

// ---- Configuration frames ----------------------------------------------------------------

Result<std::size_t> encode(const FlightConfigFrame& f, std::span<std::uint8_t> out) noexcept {
  BeWriter w(out);
  const FlightLoopConfig& c = f.config;
  w.f64(c.dose_mass_kg);
  w.f64(c.rate_hz);
  w.f64(c.close_lead_s);
  w.f64(c.mass_sigma_kg);
  w.f64(c.jam_window_s);
  w.f64(c.dose_timeout_s);
  w.f64(c.max_time_step_s);
  w.u16(c.invalid_close_ticks);
  w.u16(c.load_frozen_ticks);
  w.u8(static_cast<std::uint8_t>((c.vibrator ? 1u : 0u) | (c.lockstep ? 2u : 0u)));
  w.u8(f.table_rows);
  if (w.status() != Status::ok) return std::unexpected(w.status());
  return w.size();
}

Result<std::size_t> encode(const FlightTableChunk& f, std::span<std::uint8_t> out) noexcept {
  BeWriter w(out);
  w.u8(f.first);
  w.u8(f.count);
  for (std::size_t i = 0; i < FlightTableChunk::kRows; ++i) {
    w.f64(f.g_m_s2[i]);
    w.f64(f.rate_kg_s[i]);
  }
  if (w.status() != Status::ok) return std::unexpected(w.status());
  return w.size();
}

Result<FlightConfigFrame> decode_flight_config(std::span<const std::uint8_t> in) noexcept {
  if (in.size() != kFlightConfigFrameSize) return std::unexpected(Status::malformed);
  BeReader r(in);
  FlightConfigFrame f;
  FlightLoopConfig& c = f.config;
  c.dose_mass_kg = r.f64();
  c.rate_hz = r.f64();
  c.close_lead_s = r.f64();
  c.mass_sigma_kg = r.f64();
  c.jam_window_s = r.f64();
  c.dose_timeout_s = r.f64();
  c.max_time_step_s = r.f64();
  c.invalid_close_ticks = r.u16();
  c.load_frozen_ticks = r.u16();
  const std::uint8_t flags = r.u8();
  f.table_rows = r.u8();
  if (r.status() != Status::ok || (flags & ~3u) != 0 || f.table_rows < 2 ||
      f.table_rows > kMaxTablePoints) {
    return std::unexpected(Status::malformed);
  }
  c.vibrator = (flags & 1u) != 0;
  c.lockstep = (flags & 2u) != 0;
  return f;
}

Result<FlightTableChunk> decode_flight_table_chunk(std::span<const std::uint8_t> in) noexcept {
  if (in.size() != kFlightTableChunkSize) return std::unexpected(Status::malformed);
  BeReader r(in);
  FlightTableChunk f;
  f.first = r.u8();
  f.count = r.u8();
  for (std::size_t i = 0; i < FlightTableChunk::kRows; ++i) {
    f.g_m_s2[i] = r.f64();
    f.rate_kg_s[i] = r.f64();
  }
  if (r.status() != Status::ok || f.count == 0 || f.count > FlightTableChunk::kRows ||
      std::size_t{f.first} + f.count > kMaxTablePoints) {
    return std::unexpected(Status::malformed);
  }
  return f;
}

}  // namespace dosekit::flight
