// The replay loop (see replay.hpp). Lockstep: per tick the bench sends the sensor frame and
// a clock packet, then waits for the flight side's "step done" (its telemetry and command
// come before it); the clock and hello packets are the harness's own and never faulted. The
// link (UDP to a process, or a serial line to an emulated Cortex-M7) is flight_link.hpp's.
// Realtime: frames are paced to the wall clock and whatever came back is used.
#include "dosekit/hil/replay.hpp"

#include <poll.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <span>

#include "dosekit/flight/link_frames.hpp"
#include "dosekit/flight/space_packet.hpp"
#include "dosekit/hil/flight_process.hpp"
#include "dosekit/hil/udp.hpp"

namespace dosekit::hil {
namespace fl = dosekit::flight;
namespace lk = dosekit::flight::link;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Packs a payload into a Space Packet with the per-APID sequence count.
class PacketWriter {
 public:
  Bytes make(std::uint16_t apid, fl::PacketType type, std::span<const std::uint8_t> payload) {
    fl::SpacePacketHeader h;
    h.type = type;
    h.apid = apid;
    h.seq_count = static_cast<std::uint16_t>(m_seq[apid & 0x7FF]++ & fl::kMaxSeqCount);
    Bytes out(fl::kPrimaryHeaderSize + payload.size() + fl::kCrcSize);
    auto n = fl::encode_space_packet(h, payload, out);
    if (!n) throw LinkError(std::string("encode_space_packet: ") + fl::to_string(n.error()));
    out.resize(*n);
    return out;
  }

 private:
  std::array<std::uint16_t, 0x800> m_seq{};
};

template <class Frame>
Bytes payload_of(const Frame& f) {
  std::array<std::uint8_t, 64> buf{};
  auto n = lk::encode(f, buf);
  if (!n) throw LinkError("link frame encode failed");
  return Bytes(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(*n));
}

std::uint32_t to_ms(double t_s) {
  return static_cast<std::uint32_t>(std::llround(std::max(0.0, t_s) * 1000.0));
}

// The bench's receiving side: inbound faults, decoding, per-APID sequence checks.
struct Inbound {
  explicit Inbound(FaultInjector f) : faults(std::move(f)) {}
  FaultInjector faults;
  std::uint64_t received = 0;
  std::uint64_t rejected = 0;
  std::optional<std::uint16_t> last_seq_tm, last_seq_cmd;
  std::optional<lk::ActuatorCommand> cmd;
  std::optional<std::uint32_t> step_done;
  std::vector<lk::Telemetry> telemetry;  // accepted this round

  void handle(const Bytes& raw) {
    ++received;
    const std::array<std::uint16_t, 3> harness{lk::kApidStepDone, lk::kApidHello, 0};
    auto hdr_ok = fl::decode_space_packet(raw, std::span<const std::uint16_t>(harness.data(), 2));
    if (hdr_ok) {  // harness packets are not faulted
      if (hdr_ok->header.apid == lk::kApidStepDone) {
        if (auto c = lk::decode_clock_tick(hdr_ok->payload)) step_done = c->tick;
      }
      return;
    }
    for (const Bytes& pkt : faults.apply(raw)) decode_data(pkt);
  }

  void decode_data(const Bytes& pkt) {
    const std::array<std::uint16_t, 2> data{lk::kApidTelemetry, lk::kApidCommand};
    auto d = fl::decode_space_packet(pkt, data);
    if (!d) {
      ++rejected;
      return;
    }
    auto& last = d->header.apid == lk::kApidTelemetry ? last_seq_tm : last_seq_cmd;
    if (last && !lk::seq_newer(d->header.seq_count, *last)) {  // duplicate or overtaken
      ++rejected;
      return;
    }
    if (d->header.apid == lk::kApidTelemetry) {
      auto tm = lk::decode_telemetry(d->payload);
      if (!tm) {
        ++rejected;
        return;
      }
      telemetry.push_back(*tm);
    } else {
      auto c = lk::decode_actuator_command(d->payload);
      if (!c) {
        ++rejected;
        return;
      }
      cmd = *c;
    }
    last = d->header.seq_count;
  }
};

void score(const ReplayConfig& cfg, double t0, double rate_hz, ReplayResult& r) {
  const Tolerances& tol = cfg.tol;
  auto fail = [&r](std::string why) { r.failures.push_back(std::move(why)); };
  if (!r.error.empty()) fail(r.error);
  if (r.overdose_limit_kg && r.error.empty()) {
    // A fault run: the gate must end closed, the over-dose within what flows in the span.
    if (!r.gate_closed_s) fail("fault run: the gate was still open at the end of the run");
    if (r.overdose_kg && *r.overdose_kg > *r.overdose_limit_kg) {
      fail("fault run: over-dose " + std::to_string(*r.overdose_kg) + " kg exceeds " +
           std::to_string(*r.overdose_limit_kg) + " kg (largest flow x " +
           std::to_string(r.detection_span_s) + " s)");
    }
  }
  // A frozen load cell leaves the flight side blind: the dose cannot be delivered, only
  // stopped, so the dose criteria below do not apply.
  const bool blind = cfg.freeze_load_cell_at_s.has_value();

  // Estimate at the lead time: the latest intact telemetry at or before t_true - lead.
  if (blind) {
    // (fault run: scored above)
  } else if (r.t_dose_true_s) {
    const double t_at = *r.t_dose_true_s - tol.lead_time_s;
    long k = static_cast<long>(std::floor((t_at - t0) * rate_hz + 1e-9));
    k = std::min<long>(k, static_cast<long>(r.trace.size()) - 1);
    auto take = [&](const TraceRow& row) {
      r.t_estimate_made_s = row.t_s;
      r.t_dose_est_s = row.t_s + row.ttd_est_s;
      r.dose_error_s = *r.t_dose_est_s - *r.t_dose_true_s;
      const double rate = plant_rate_kg_s(cfg.plant, cfg.table, row.g_m_s2);
      if (rate > 0.0) {
        r.t_dose_oracle_s = row.t_s + std::max(0.0, r.dose_mass_kg - row.mass_true_kg) / rate;
        r.dose_error_vs_oracle_s = *r.t_dose_est_s - *r.t_dose_oracle_s;
      }
    };
    // The latest valid estimate within 1 s before the lead point; failing that (the plant was
    // jammed or the data stale there) the first valid one after it.
    for (long i = k; i >= 0; --i) {
      const TraceRow& row = r.trace[static_cast<std::size_t>(i)];
      if (row.t_s < t_at - 1.0) break;
      if (row.have_tm && row.ttd_valid) {
        take(row);
        break;
      }
    }
    for (std::size_t i = static_cast<std::size_t>(std::max(0L, k + 1));
         !r.dose_error_s && i < r.trace.size(); ++i) {
      const TraceRow& row = r.trace[i];
      if (row.t_s >= *r.t_dose_true_s) break;
      if (row.have_tm && row.ttd_valid) take(row);
    }
    if (!r.dose_error_s) {
      fail("no valid time-to-dose estimate before the dose was delivered");
    } else if (!r.dose_error_vs_oracle_s) {
      fail("no oracle prediction at the estimate's instant (no flow at the true g)");
    } else if (std::fabs(*r.dose_error_vs_oracle_s) > tol.dose_time_s) {
      fail("dose time error against the oracle " + std::to_string(*r.dose_error_vs_oracle_s) +
           " s exceeds " + std::to_string(tol.dose_time_s) + " s");
    }
  } else {
    fail("the dose was never delivered (gate not closed at dose, true mass short of it)");
  }
  if (blind) {
    // (fault run: scored above)
  } else if (r.t_gate_closed_s) {
    const double rel = (r.delivered_kg - r.dose_mass_kg) / r.dose_mass_kg;
    if (std::fabs(rel) > tol.dose_mass_rel) {
      fail("delivered mass off the dose by " + std::to_string(100.0 * rel) + " %");
    }
  } else if (r.error.empty()) {
    fail("the flight side never closed the gate at dose");
  }

  // Jams: a true jam is detected if "jammed" is reported between its start and 1 s after
  // its end; "jammed" episodes overlapping no such window are false alarms.
  r.jam_events_true = static_cast<int>(r.jams.size());
  const double t_end = r.trace.empty() ? t0 : r.trace.back().t_s;
  std::vector<std::pair<double, double>> windows;
  double worst = -1.0;
  for (const JamEvent& j : r.jams) {
    const double end = j.t_end_s >= 0.0 ? j.t_end_s : t_end;
    windows.emplace_back(j.t_start_s, end + 1.0);
    const bool detectable = end - j.t_start_s >= tol.jam_min_duration_s;
    if (detectable) ++r.jam_events_detectable;
    std::optional<double> first;
    for (const TraceRow& row : r.trace) {
      if (row.t_s < j.t_start_s || row.t_s > end + 1.0) continue;
      if (row.have_tm && row.health == static_cast<int>(lk::LinkHealth::jammed)) {
        first = row.t_s;
        break;
      }
    }
    if (first) {
      ++r.jam_events_detected;
      worst = std::max(worst, *first - j.t_start_s);
    } else if (detectable) {
      fail("jam at t=" + std::to_string(j.t_start_s) + " s was not detected");
    }
  }
  if (worst >= 0.0) {
    r.jam_detect_latency_s = worst;
    if (worst > tol.jam_latency_s) {
      fail("jam detection latency " + std::to_string(worst) + " s exceeds " +
           std::to_string(tol.jam_latency_s) + " s");
    }
  }
  bool in_episode = false;
  for (const TraceRow& row : r.trace) {
    const bool jam_reported = row.have_tm && row.health == static_cast<int>(lk::LinkHealth::jammed);
    if (jam_reported && !in_episode) {
      const bool explained = std::any_of(windows.begin(), windows.end(), [&](const auto& w) {
        return row.t_s >= w.first && row.t_s <= w.second;
      });
      // Below 0.05 g0 nothing drives the grains and the prior flow at the measured g is under
      // the load cell's resolution: "flow stopped while the gate is open" is then literally
      // true and not a false alarm of the detector; counted apart.
      const bool no_gravity = std::fabs(row.g_m_s2) < 0.05 * kG0 && row.flow_true_kg_s == 0.0;
      if (!explained && no_gravity)
        ++r.jam_alarms_no_gravity;
      else if (!explained)
        ++r.jam_false_alarms;
    }
    if (row.have_tm) in_episode = jam_reported;
  }
  if (r.jam_false_alarms > 0) fail(std::to_string(r.jam_false_alarms) + " false jam alarm(s)");
  if (r.flight_exit_code && *r.flight_exit_code != 0)
    fail("flight side ended with " + r.flight_exit);
  r.pass = r.failures.empty();
}

}  // namespace

double fail_safe_detection_span_s(const ReplayConfig& cfg) {
  return static_cast<double>(cfg.load_frozen_ticks + 6 + cfg.invalid_close_ticks) /
         cfg.sensors.rate_hz;
}

double default_dose_mass_kg(const GravityProfile& profile, const GroundTable& table,
                            const PlantConfig& plant) {
  const double t_target = scenario_defaults(profile).dose_target_time_s;
  const double dt = 1e-3;
  double m = 0.0;
  for (double t = profile.start_s(); t < t_target; t += dt) {
    m += plant_rate_kg_s(plant, table, profile.at(t).g_m_s2) * dt;
  }
  m = std::min(m, plant.hopper_mass_kg);
  return std::round(m * 1e4) / 1e4;  // 0.1 g resolution, as a user would type it
}

ReplayResult run_replay(const ReplayConfig& cfg, const std::function<void(double)>& progress) {
  ReplayResult r;
  const auto wall0 = Clock::now();
  const double rate = cfg.sensors.rate_hz;
  const double dt_c = 1.0 / rate;
  const int substeps = std::max(1, static_cast<int>(std::lround(dt_c / cfg.plant_dt_s)));
  const double dt_p = dt_c / substeps;
  const double t0 = cfg.profile.start_s();
  const int n_ticks = static_cast<int>(std::floor(cfg.profile.duration_s() * rate)) + 1;

  r.dose_mass_kg = cfg.dose_mass_kg ? *cfg.dose_mass_kg
                                    : default_dose_mass_kg(cfg.profile, cfg.table, cfg.plant);
  if (!(r.dose_mass_kg > 0.0)) throw LinkError("dose mass must be > 0");

  Plant plant(cfg.table, cfg.plant, cfg.seed);
  SensorConfig scfg = cfg.sensors;
  scfg.dropout_p = cfg.sensor_dropout_p;
  scfg.spike_p = cfg.sensor_spike_p;
  Sensors sensors(scfg, cfg.seed);
  FaultInjector up(cfg.faults, cfg.seed, 0);
  Inbound in(FaultInjector(cfg.faults, cfg.seed, 1));

  FlightLaunch launch;
  launch.target = cfg.flight_target;
  launch.table_path = cfg.table_path;
  launch.log_path = cfg.flight_log;
  if (cfg.flight_target == FlightTarget::host) {
    launch.flight_exe = cfg.flight_exe.empty() ? find_flight_executable() : cfg.flight_exe;
    if (launch.flight_exe.empty()) {
      throw LinkError(
          "dosekit-flight not found (set DOSEKIT_FLIGHT_EXE or build target dosekit-flight)");
    }
  } else {
    launch.qemu = cfg.qemu.empty() ? find_qemu_system_arm() : cfg.qemu;
    launch.flight_image = cfg.flight_image.empty() ? find_flight_image() : cfg.flight_image;
    launch.pil_link = cfg.pil_link;
    if (launch.qemu.empty()) {
      throw LinkError("qemu-system-arm not found (install the Debian package qemu-system-arm)");
    }
    if (launch.flight_image.empty()) {
      throw LinkError(
          "dosekit-flight-m7.elf not found (build it: cmake --preset "
          "cross-arm-none-eabi && cmake --build --preset cross-arm-none-eabi "
          "--target dosekit-flight-m7)");
    }
    if (cfg.mode != Mode::lockstep)
      throw LinkError("the cortex-m7 flight target runs lockstep only");
    if (cfg.faults.reorder_p > 0) throw LinkError("a serial line does not reorder: no --reorder");
  }
  flight::FlightLoopConfig fc;
  fc.dose_mass_kg = r.dose_mass_kg;
  fc.rate_hz = rate;
  fc.close_lead_s = cfg.close_lead_s;
  fc.lockstep = cfg.mode == Mode::lockstep;
  fc.vibrator = cfg.vibrator.value_or(scenario_defaults(cfg.profile).vibrator);
  fc.dose_timeout_s = cfg.dose_timeout_s.value_or(cfg.profile.duration_s());
  fc.invalid_close_ticks = static_cast<std::uint16_t>(cfg.invalid_close_ticks);
  fc.load_frozen_ticks = static_cast<std::uint16_t>(cfg.load_frozen_ticks);
  const std::unique_ptr<FlightLink> link = start_flight_link(launch, fc);
  FlightProcess& child = link->process();
  const int timeout_ms = static_cast<int>(std::lround(cfg.flight_timeout_s * 1000.0));

  auto finish_child = [&](bool kill) {
    if (kill) child.kill_now();
    if (!child.wait_for_exit(timeout_ms)) {
      child.kill_now();
      child.wait_for_exit(timeout_ms);
    }
    r.flight_exit_code = child.exit_code();
    r.flight_exit = child.describe_exit();
  };
  auto died = [&](const std::string& when) {
    finish_child(false);
    r.error = "flight side " + r.flight_exit + " " + when + "; replay stopped";
  };

  // Hello: the flight side is up (process start-up on a loaded machine; an emulator's boot).
  {
    const int hello_ms =
        std::max(timeout_ms, cfg.flight_target == FlightTarget::host ? 2000 : 10000);
    const std::string why = link->handshake(hello_ms);
    if (!why.empty()) {
      finish_child(true);
      r.error = "flight side " + why + " (" + r.flight_exit + ")";
    }
  }

  PacketWriter writer;
  auto send_data = [&](const Bytes& b) { r.packets_sent += link->send_data(b, up); };
  auto send_harness = [&](const Bytes& b) {
    link->send_harness(b);
    ++r.packets_sent;
  };
  bool gate = false, vib = false;
  bool killed = false;
  bool gate_was_open = false;
  bool closed = false;  // closed since the latest open -> closed transition, at closed_at_s
  double closed_at_s = 0.0;
  std::optional<double> held_load;  // --freeze-load-cell: the reading held from then on
  std::optional<double> settle_until;
  lk::Telemetry last_tm{};
  bool any_tm = false;
  auto absorb_telemetry = [&]() {
    for (const auto& tm : in.telemetry) {
      if (tm.tick < r.trace.size()) {
        TraceRow& row = r.trace[tm.tick];
        row.have_tm = true;
        row.flow_est_kg_s = tm.flow_kg_s;
        row.flow_sigma_kg_s = tm.flow_sigma_kg_s;
        row.mass_est_kg = tm.mass_kg;
        row.ttd_est_s = tm.time_to_dose_s;
        row.ttd_sigma_s = tm.time_to_dose_sigma_s;
        row.ttd_valid = (tm.flags & lk::kTtdValid) != 0;
        row.stale = (tm.flags & lk::kDataStale) != 0;
        row.health = static_cast<int>(tm.health);
      }
      if (!any_tm || tm.tick >= last_tm.tick) last_tm = tm;
      any_tm = true;
    }
    in.telemetry.clear();
  };
  auto drain = [&](int timeout) -> bool {  // false: child died
    const auto w = link->wait(timeout);
    if (w == WaitOutcome::child_exited) return false;
    if (w == WaitOutcome::datagram) {
      while (auto d = link->receive()) in.handle(*d);
    }
    return true;
  };

  const auto rt0 = Clock::now();
  for (int k = 0; r.error.empty() && k < n_ticks; ++k) {
    const double t = t0 + k * dt_c;
    if (cfg.kill_flight_at_s && !killed && t >= *cfg.kill_flight_at_s) {
      child.kill_now();  // the bench is not told: it must notice by itself
      killed = true;
    }
    const GravityPoint gp = cfg.profile.at(t);
    SensorSample s = sensors.sample(gp.g_m_s2, plant.delivered_kg(), vib);
    if (cfg.freeze_load_cell_at_s && t >= *cfg.freeze_load_cell_at_s) {
      if (!held_load && s.load_valid) held_load = s.load_kg;  // the first reading from then on
      if (held_load) {
        s.load_kg = *held_load;
        s.load_valid = true;  // a frozen cell does not know it is frozen
      }
    }
    const bool jumped = cfg.clock_jump_at_s && t >= *cfg.clock_jump_at_s;
    TraceRow row;
    row.t_s = t;
    row.g_m_s2 = gp.g_m_s2;
    row.gx_m_s2 = gp.gx_m_s2;
    row.gy_m_s2 = gp.gy_m_s2;
    row.accel_meas_m_s2 = s.accel_m_s2;
    row.load_meas_kg = s.load_kg;
    row.accel_valid = s.accel_valid;
    row.load_valid = s.load_valid;
    row.mass_true_kg = plant.delivered_kg();
    r.trace.push_back(row);

    lk::SensorFrame f;
    f.tick = static_cast<std::uint32_t>(k);
    f.t_ms = to_ms(t - t0 + (jumped ? cfg.clock_jump_by_s : 0.0));  // the flight side's clock
    f.accel_m_s2 = static_cast<float>(s.accel_m_s2);
    f.load_kg = static_cast<float>(s.load_kg);
    f.flags = static_cast<std::uint8_t>((s.accel_valid ? lk::kAccelValid : 0) |
                                        (s.load_valid ? lk::kLoadValid : 0) |
                                        (gate ? lk::kGateOpen : 0) | (vib ? lk::kVibratorOn : 0));

    if (cfg.mode == Mode::realtime) {
      // Pace: receive until this tick's wall-clock time, then send.
      const auto due =
          rt0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t - t0));
      while (true) {
        const auto left =
            std::chrono::duration_cast<std::chrono::milliseconds>(due - Clock::now()).count();
        if (left <= 0) break;
        if (!drain(static_cast<int>(left))) {
          died("at t=" + std::to_string(t) + " s (tick " + std::to_string(k) + ")");
          break;
        }
      }
      if (!r.error.empty()) break;
      while (auto d = link->receive()) in.handle(*d);
      absorb_telemetry();
      if (any_tm && t - (t0 + last_tm.tick * dt_c) > cfg.flight_timeout_s) {
        finish_child(true);
        r.error = "flight side sent no telemetry for " + std::to_string(cfg.flight_timeout_s) +
                  " s at t=" + std::to_string(t) + " s; replay stopped";
        break;
      }
      send_data(writer.make(lk::kApidSensor, fl::PacketType::tc, payload_of(f)));
    } else {
      send_data(writer.make(lk::kApidSensor, fl::PacketType::tc, payload_of(f)));
      lk::ClockTick c{static_cast<std::uint32_t>(k), f.t_ms, lk::ClockAction::step};
      send_harness(writer.make(lk::kApidClock, fl::PacketType::tc, payload_of(c)));
      const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
      while (!(in.step_done && *in.step_done >= static_cast<std::uint32_t>(k))) {
        const auto left =
            std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
        if (left <= 0) {
          finish_child(true);
          r.error = "flight side did not answer tick " + std::to_string(k) +
                    " (t=" + std::to_string(t) + " s) within " +
                    std::to_string(cfg.flight_timeout_s) + " s; replay stopped";
          break;
        }
        if (!drain(static_cast<int>(left))) {
          died("at t=" + std::to_string(t) + " s (tick " + std::to_string(k) + ")");
          break;
        }
      }
      if (!r.error.empty()) break;
      absorb_telemetry();
    }
    if (in.cmd) {
      gate = in.cmd->gate_open;
      vib = in.cmd->vibrator_on;
      if (in.cmd->dose_done && !r.t_gate_closed_s) {
        r.t_gate_closed_s = t;
        settle_until = t + cfg.settle_s;
        // Closed a hair before the true mass reached the dose: the dose ends here (the
        // delivered-mass tolerance judges the shortfall).
        if (!r.t_dose_true_s) r.t_dose_true_s = t;
      }
    }
    if (gate) {
      gate_was_open = true;
      closed = false;
    } else if (gate_was_open && !closed) {
      closed = true;
      closed_at_s = t;
    }
    TraceRow& cur = r.trace.back();
    cur.gate_open = gate;
    cur.vibrator_on = vib;
    double moved = 0.0;
    for (int i = 0; i < substeps; ++i) {
      const double ts = t + i * dt_p;
      const double before = plant.delivered_kg();
      plant.step(ts, dt_p, cfg.profile.at(ts).g_m_s2, gate, vib);
      moved += plant.delivered_kg() - before;
      if (!r.t_dose_true_s && plant.delivered_kg() >= r.dose_mass_kg) {
        // Crossing time inside the substep, linear.
        const double frac =
            (r.dose_mass_kg - before) / std::max(1e-300, plant.delivered_kg() - before);
        r.t_dose_true_s = ts + frac * dt_p;
      }
    }
    cur.flow_true_kg_s = moved / dt_c;
    cur.jammed_true = plant.jammed();
    r.ticks = k + 1;
    r.sim_time_s = t + dt_c - t0;
    if (progress && (k % 500 == 0)) progress(static_cast<double>(k) / n_ticks);
    if (settle_until && t >= *settle_until) break;
  }

  if (r.error.empty()) {
    // Orderly end: a last look for late telemetry, then the shutdown clock.
    if (cfg.mode == Mode::realtime) {
      // The answer to the last frame: wait one more tick (bounded by the deadline, since a
      // realtime flight side keeps sending stale telemetry while no frames come).
      const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                               std::chrono::duration<double>(2.0 * dt_c + 0.05));
      while (true) {
        const auto left =
            std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
        if (left <= 0 || link->wait(static_cast<int>(left)) != WaitOutcome::datagram) break;
        while (auto d = link->receive()) in.handle(*d);
      }
    }
    absorb_telemetry();
    lk::ClockTick c{static_cast<std::uint32_t>(r.ticks), to_ms(r.sim_time_s),
                    lk::ClockAction::shutdown};
    send_harness(writer.make(lk::kApidClock, fl::PacketType::tc, payload_of(c)));
    finish_child(false);
  }
  r.delivered_kg = plant.delivered_kg();
  if (r.error.empty() && closed) {
    r.gate_closed_s = closed_at_s;
    r.overdose_kg = std::max(0.0, r.delivered_kg - r.dose_mass_kg);
  }
  r.detection_span_s = fail_safe_detection_span_s(cfg);
  if (cfg.clock_jump_at_s || cfg.freeze_load_cell_at_s) {
    double peak = 0.0;
    for (const TraceRow& row : r.trace) {
      peak = std::max(peak, plant_rate_kg_s(cfg.plant, cfg.table, row.g_m_s2));
    }
    r.overdose_limit_kg = peak * r.detection_span_s;
  }
  r.jams = plant.jams();
  r.faults_up = up.counts();
  r.faults_down = in.faults.counts();
  r.packets_received = in.received;
  r.packets_rejected_bench = in.rejected;
  if (any_tm) {
    r.packets_rejected = last_tm.packets_rejected;
    r.flight_frames_accepted = last_tm.frames_accepted;
    r.flight_stale_steps = last_tm.stale_steps;
    r.flight_time_invalid = last_tm.time_invalid;
    r.flight_time_backwards = last_tm.time_backwards;
    r.flight_time_jumps = last_tm.time_jumps;
    r.flight_time_rebases = last_tm.time_rebases;
  }
  r.wall_time_s = seconds_since(wall0);
  score(cfg, t0, rate, r);
  return r;
}

}  // namespace dosekit::hil
