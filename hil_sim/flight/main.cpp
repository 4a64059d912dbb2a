// dosekit-flight: the flight side of the HIL link. Links flightlib only (CMake and
// tests/hil_sim/test_flight_link.cpp check it). Receives CCSDS sensor frames over UDP on
// 127.0.0.1, runs the DoseEstimator and the DoseController, sends telemetry and actuator
// commands back. Flight-style: no heap after start-up, no exceptions; every datagram is
// validated (CRC, header, APID, sequence count, payload ranges) and garbage is counted, never
// trusted.
//
// Every status a flightlib call returns is acted on: the estimator's is counted by reason (its
// health carries the consequence), a controller error closes the gate, a frame that cannot be
// encoded or sent is counted; the counts are printed at exit. A load-cell reading repeated bit
// for bit --load-frozen-ticks times is frozen and handed to the estimator as invalid (stale).
//
// usage: dosekit-flight --bench-port P --table FILE.csv --dose-mass KG [--rate-hz 50]
//        [--close-lead-s 0.02] [--mass-sigma KG] [--jam-window-s 1] [--mode lockstep|realtime]
//        [--idle-exit-s 10] [--vibrator on|off] [--dose-timeout-s 600]
//        [--invalid-close-ticks 5] [--load-frozen-ticks 12] [--max-time-step-s 1]
// The controller runs on the control-step count (tick / rate), the estimator on the sensor
// frames' time stamps, so a stepped time stamp never reaches the dose timeout.
// Exit codes: 0 orderly shutdown, 2 bad arguments or table, 3 bench silent for idle-exit-s,
// 4 socket failure.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "dosekit/flight/dose_controller.hpp"
#include "dosekit/flight/dose_estimator.hpp"
#include "dosekit/flight/flow_prior.hpp"
#include "dosekit/flight/flow_table.hpp"
#include "dosekit/flight/frozen_reading.hpp"
#include "dosekit/flight/link_frames.hpp"
#include "dosekit/flight/space_packet.hpp"

namespace {

namespace fl = dosekit::flight;
namespace lk = dosekit::flight::link;
using Real = double;

struct Options {
  unsigned bench_port = 0;
  const char* table = nullptr;
  Real dose_mass_kg = 0;
  Real rate_hz = 50;
  Real close_lead_s = Real(0.02);
  Real mass_sigma_kg = Real(2e-4);
  Real jam_window_s = Real(1.0);
  Real idle_exit_s = 10;
  bool lockstep = true;
  bool vibrator = true;
  Real dose_timeout_s = 600;
  Real invalid_close_ticks = 5;
  Real load_frozen_ticks = 12;  // 0: no frozen-reading check
  Real max_time_step_s = 1;
};

int usage(const char* msg, const char* arg) {
  std::fprintf(stderr, "dosekit-flight: %s%s%s\n", msg, arg ? " " : "", arg ? arg : "");
  return 2;
}

bool parse_real(const char* s, Real& out) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s, &end);
  if (end == s || *end != '\0' || errno == ERANGE || !std::isfinite(v)) return false;
  out = static_cast<Real>(v);
  return true;
}

int parse_options(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const char* k = argv[i];
    if (i + 1 >= argc) return usage("missing value for", k);
    const char* v = argv[++i];
    Real x = 0;
    if (std::strcmp(k, "--bench-port") == 0) {
      if (!parse_real(v, x) || x < 1 || x > 65535 || x != std::floor(x))
        return usage("bad --bench-port", v);
      o.bench_port = static_cast<unsigned>(x);
    } else if (std::strcmp(k, "--table") == 0) {
      o.table = v;
    } else if (std::strcmp(k, "--vibrator") == 0) {
      if (std::strcmp(v, "on") == 0)
        o.vibrator = true;
      else if (std::strcmp(v, "off") == 0)
        o.vibrator = false;
      else
        return usage("bad --vibrator (on|off):", v);
    } else if (std::strcmp(k, "--mode") == 0) {
      if (std::strcmp(v, "lockstep") == 0)
        o.lockstep = true;
      else if (std::strcmp(v, "realtime") == 0)
        o.lockstep = false;
      else
        return usage("bad --mode (lockstep|realtime):", v);
    } else {
      Real* dst = nullptr;
      if (std::strcmp(k, "--dose-mass") == 0)
        dst = &o.dose_mass_kg;
      else if (std::strcmp(k, "--rate-hz") == 0)
        dst = &o.rate_hz;
      else if (std::strcmp(k, "--close-lead-s") == 0)
        dst = &o.close_lead_s;
      else if (std::strcmp(k, "--mass-sigma") == 0)
        dst = &o.mass_sigma_kg;
      else if (std::strcmp(k, "--jam-window-s") == 0)
        dst = &o.jam_window_s;
      else if (std::strcmp(k, "--idle-exit-s") == 0)
        dst = &o.idle_exit_s;
      else if (std::strcmp(k, "--dose-timeout-s") == 0)
        dst = &o.dose_timeout_s;
      else if (std::strcmp(k, "--invalid-close-ticks") == 0)
        dst = &o.invalid_close_ticks;
      else if (std::strcmp(k, "--load-frozen-ticks") == 0)
        dst = &o.load_frozen_ticks;
      else if (std::strcmp(k, "--max-time-step-s") == 0)
        dst = &o.max_time_step_s;
      else
        return usage("unknown option", k);
      if (!parse_real(v, *dst) || *dst < 0) return usage("bad value for", k);
    }
  }
  if (o.bench_port == 0) return usage("missing --bench-port", nullptr);
  if (o.table == nullptr) return usage("missing --table", nullptr);
  if (!(o.dose_mass_kg > 0)) return usage("--dose-mass must be > 0", nullptr);
  if (!(o.rate_hz > 0)) return usage("--rate-hz must be > 0", nullptr);
  if (!(o.dose_timeout_s > 0)) return usage("--dose-timeout-s must be > 0", nullptr);
  const auto whole = [](Real v, Real lo) { return v >= lo && v <= 65535 && v == std::floor(v); };
  if (!whole(o.invalid_close_ticks, 1))
    return usage("--invalid-close-ticks must be a whole number in 1..65535", nullptr);
  if (!whole(o.load_frozen_ticks, 0) || o.load_frozen_ticks == 1)
    return usage("--load-frozen-ticks must be 0 (off) or a whole number in 2..65535", nullptr);
  if (!(o.max_time_step_s * o.rate_hz > 1))
    return usage("--max-time-step-s must exceed one tick (1 / --rate-hz)", nullptr);
  return 0;
}

// Reads the ground table CSV (g_m_s2,mass_rate_kg_s,...) into fixed arrays: first two columns.
int load_table(const char* path, fl::FlowTable<Real>& table) {
  std::FILE* f = std::fopen(path, "r");
  if (f == nullptr) return usage("cannot open table", path);
  std::array<double, fl::kMaxTablePoints> g{}, rate{};
  std::size_t n = 0;
  char line[512];
  int line_no = 0;
  bool header = false;
  int rc = 0;
  while (std::fgets(line, sizeof line, f) != nullptr) {
    ++line_no;
    if (line[0] == '#' || line[0] == '\n' || line[0] == '\r') continue;
    if (!header) {
      header = true;
      if (std::strncmp(line, "g_m_s2,mass_rate_kg_s", 21) != 0) {
        rc = usage("table header must start with g_m_s2,mass_rate_kg_s:", path);
        break;
      }
      continue;
    }
    char* end = nullptr;
    const double gv = std::strtod(line, &end);
    if (end == line || *end != ',') {
      std::fprintf(stderr, "dosekit-flight: %s:%d: bad g_m_s2\n", path, line_no);
      rc = 2;
      break;
    }
    char* p = end + 1;
    const double rv = std::strtod(p, &end);
    if (end == p) {
      std::fprintf(stderr, "dosekit-flight: %s:%d: bad mass_rate_kg_s\n", path, line_no);
      rc = 2;
      break;
    }
    if (n == g.size()) {
      rc = usage("table has more than 64 rows:", path);
      break;
    }
    g[n] = gv;
    rate[n] = rv;
    ++n;
  }
  std::fclose(f);
  if (rc != 0) return rc;
  if (table.configure(std::span<const double>(g.data(), n),
                      std::span<const double>(rate.data(), n)) != fl::Status::ok) {
    return usage("table rejected by FlowTable::configure:", path);
  }
  return 0;
}

lk::LinkHealth to_link(fl::DoseHealth h) {
  switch (h) {
    case fl::DoseHealth::nominal:
      return lk::LinkHealth::nominal;
    case fl::DoseHealth::slow:
      return lk::LinkHealth::slow;
    case fl::DoseHealth::jammed:
      return lk::LinkHealth::jammed;
    case fl::DoseHealth::resumed:
      return lk::LinkHealth::resumed;
    case fl::DoseHealth::stale:
      return lk::LinkHealth::stale;
    case fl::DoseHealth::implausible:
      return lk::LinkHealth::implausible;
    case fl::DoseHealth::not_started:
      return lk::LinkHealth::unknown;
    case fl::DoseHealth::time_fault:  // the link has no own code: the data was not usable
      return lk::LinkHealth::stale;
  }
  return lk::LinkHealth::unknown;
}

double now_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Counters {
  std::uint32_t accepted = 0, rejected = 0, stale_steps = 0;
  std::uint32_t bad_crc = 0, malformed = 0, unknown_apid = 0, old_seq = 0, bad_payload = 0;
  // Statuses of the flightlib calls of a step (see the header comment).
  std::uint32_t est_stale = 0, est_implausible = 0, est_other = 0, load_frozen = 0;
  std::uint32_t ctl_rejected = 0, ctl_holding_steps = 0, send_failed = 0;
};

class FlightSide {
 public:
  FlightSide(const Options& o, int fd, const sockaddr_in& bench)
      : m_o(o), m_fd(fd), m_bench(bench) {}

  int configure(const fl::FlowTable<Real>& table) {
    auto prior = fl::FlowPrior<Real>::table(table.view());
    if (!prior) return usage("flow prior rejected the table", nullptr);
    fl::DoseConfig<Real> c;
    c.prior = *prior;
    c.target_mass_kg = m_o.dose_mass_kg;
    c.mass_sigma_kg = m_o.mass_sigma_kg > 0 ? m_o.mass_sigma_kg : Real(2e-4);
    // Process noise derived from the bench (docs/estimator.md, "Noise model of the bench"):
    // the plant's flow at a given g is constant (hil_sim/src/plant.cpp: flow_scale x table(g),
    // no fluctuation term), so the flow and the correction get only floors, and the one
    // process noise left is the accelerometer's through the prior (hil_sim/src/sensors.cpp:
    // 0.02 m/s^2 white; its 0.005 m/s^2 LSB adds 0.3 %, the 0.01 m/s^2 bias goes into c).
    c.accel_sigma_m_s2 = Real(0.02);
    c.flow_noise_rel = Real(0.001);
    c.correction_noise = Real(3e-4);
    // The jam test tuned to the bench's signal to noise (docs/estimator.md, Monte Carlo): a
    // tolerance of 0.35 reaches a stop's signature sooner than 0.2 at 1-2 g/s, and a deviation
    // kept 3 ticks (not 10) re-seats the mass, so that a stop at 10-50 g/s, which the spike gate
    // rejects, reaches the test every 3 ticks.
    c.jam_flow_tolerance = Real(0.35);
    c.spike_reseat_ticks = 3;
    c.tick_s = Real(1) / m_o.rate_hz;
    c.jam_window_s = m_o.jam_window_s;
    // Five ticks without data = stale (a lost packet or two is not).
    c.stale_after_s = Real(5) * c.tick_s;
    c.max_time_step_s = m_o.max_time_step_s;
    if (const auto s = m_est.configure(c); s != fl::Status::ok) {
      std::fprintf(stderr, "dosekit-flight: estimator configure: %s\n", fl::to_string(s));
      return 2;
    }
    fl::DoseController<Real>::Config cc;
    cc.dose_mass_kg = m_o.dose_mass_kg;
    cc.close_lead_s = m_o.close_lead_s;
    cc.use_vibrator = m_o.vibrator;
    cc.invalid_close_ticks = static_cast<unsigned>(m_o.invalid_close_ticks);
    cc.dose_timeout_s = m_o.dose_timeout_s;
    if (m_o.load_frozen_ticks > 0 &&
        m_frozen.configure(static_cast<std::uint16_t>(m_o.load_frozen_ticks)) != fl::Status::ok) {
      return usage("bad --load-frozen-ticks", nullptr);
    }
    if (const auto s = m_ctl.configure(cc); s != fl::Status::ok) {
      std::fprintf(stderr, "dosekit-flight: controller configure: %s\n", fl::to_string(s));
      return 2;
    }
    return 0;
  }

  void send_hello() {
    lk::Hello h;
    send(lk::kApidHello, h);
  }

  /// Handles one datagram. Returns false on an orderly shutdown request.
  bool on_datagram(std::span<const std::uint8_t> bytes, bool truncated) {
    if (truncated) return reject(m_c.malformed);
    static constexpr std::array<std::uint16_t, 2> accepted{lk::kApidSensor, lk::kApidClock};
    auto d = fl::decode_space_packet(bytes, accepted);
    if (!d) {
      switch (d.error()) {
        case fl::Status::bad_crc:
          return reject(m_c.bad_crc);
        case fl::Status::unknown_apid:
          return reject(m_c.unknown_apid);
        default:
          return reject(m_c.malformed);
      }
    }
    const std::uint16_t apid = d->header.apid;
    if (apid == lk::kApidClock) {
      auto c = lk::decode_clock_tick(d->payload);
      if (!c) return reject(m_c.bad_payload);
      if (c->action == lk::ClockAction::shutdown) return false;
      step(c->tick, static_cast<Real>(c->t_ms) / Real(1000));
      send_step_done(*c);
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
    if (!m_o.lockstep) step(f->tick, static_cast<Real>(f->t_ms) / Real(1000));
    return true;
  }

  /// Realtime mode: nothing arrived for a while; report stale at the estimated time.
  void on_silence(double silent_s) {
    if (!m_stepped) return;
    const Real t = m_last_t + static_cast<Real>(silent_s);
    const auto ticks =
        static_cast<std::uint32_t>(std::lround(silent_s * static_cast<double>(m_o.rate_hz)));
    step(m_last_tick + ticks, t);
  }

  [[nodiscard]] const Counters& counters() const { return m_c; }
  [[nodiscard]] const fl::DoseEstimate<Real>& estimate() const { return m_est.estimate(); }

 private:
  bool reject(std::uint32_t& reason) {
    ++reason;
    ++m_c.rejected;
    return true;
  }

  void step(std::uint32_t tick, Real t_s) {
    fl::DoseSample<Real> s;
    s.gate_open = m_ctl.last().gate_open;  // commanded during the interval that ends now
    s.vibrator_on = m_ctl.last().vibrator_on;
    bool stale = false;
    if (m_have_pending) {
      s.t_s = static_cast<Real>(m_pending.t_ms) / Real(1000);
      s.accel_m_s2 = static_cast<Real>(m_pending.accel_m_s2);
      s.mass_kg = static_cast<Real>(m_pending.load_kg);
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
    const fl::Status est_status = m_est.update(s);
    bool est_ok = true;
    switch (est_status) {
      case fl::Status::ok:
        break;
      case fl::Status::stale_input:
        ++m_c.est_stale;
        break;
      case fl::Status::implausible_input:
        ++m_c.est_implausible;
        break;
      default:
        ++m_c.est_other;
        est_ok = false;
        break;
    }
    const auto& e = m_est.estimate();
    const bool usable =
        est_ok && e.health != fl::DoseHealth::stale && e.health != fl::DoseHealth::implausible &&
        e.health != fl::DoseHealth::not_started && e.health != fl::DoseHealth::time_fault;
    fl::DoseController<Real>::Input in;
    // The controller's clock is the step count (monotonic whatever the time stamps do).
    in.t_s = static_cast<Real>(tick) / m_o.rate_hz;
    if (m_stepped && in.t_s < m_last_ctl_t) in.t_s = m_last_ctl_t;
    in.delivered_mass_kg = e.mass_kg;
    in.flow_kg_s = e.flow_kg_s;
    in.estimate_valid = usable;
    in.jammed = e.health == fl::DoseHealth::jammed;
    auto cmd = m_ctl.update(in);
    fl::DoseCommand c{};  // a rejected step closes the gate (DoseCommand{} is all closed)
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
    tm.flags =
        static_cast<std::uint8_t>((e.t_done_valid ? lk::kTtdValid : 0) |
                                  (stale ? lk::kDataStale : 0) | (c.done ? lk::kDoseDone : 0));
    tm.frames_accepted = m_c.accepted;
    tm.packets_rejected = m_c.rejected;
    tm.stale_steps = m_c.stale_steps;
    tm.time_invalid = e.time_invalid;
    tm.time_backwards = e.time_backwards;
    tm.time_jumps = e.time_jumps;
    tm.time_rebases = e.time_rebases;
    send(lk::kApidTelemetry, tm);
    lk::ActuatorCommand ac;
    ac.tick = tick;
    ac.gate_open = c.gate_open;
    ac.vibrator_on = c.vibrator_on;
    ac.dose_done = c.done;
    send(lk::kApidCommand, ac);
  }

  void send_step_done(const lk::ClockTick& c) { send(lk::kApidStepDone, c); }

  template <class Frame>
  void send(std::uint16_t apid, const Frame& f) {
    std::array<std::uint8_t, 64> payload{};
    auto n = lk::encode(f, payload);
    if (!n) {
      ++m_c.send_failed;
      return;
    }
    fl::SpacePacketHeader h;
    h.type = fl::PacketType::tm;
    h.apid = apid;
    h.seq_count = static_cast<std::uint16_t>(m_seq[seq_slot(apid)]++ & fl::kMaxSeqCount);
    std::array<std::uint8_t, 96> out{};
    auto m = fl::encode_space_packet(h, std::span<const std::uint8_t>(payload.data(), *n), out);
    if (!m) {
      ++m_c.send_failed;
      return;
    }
    if (::sendto(m_fd, out.data(), *m, 0, reinterpret_cast<const sockaddr*>(&m_bench),
                 sizeof m_bench) != static_cast<ssize_t>(*m)) {
      ++m_c.send_failed;  // loopback UDP: only a full socket buffer or a closed bench
    }
  }

  Options m_o;
  int m_fd;
  sockaddr_in m_bench;
  fl::DoseEstimator<Real> m_est;
  fl::DoseController<Real> m_ctl;
  fl::FrozenReading<Real> m_frozen;
  lk::SensorFrame m_pending{};
  bool m_have_pending = false;
  bool m_have_seq = false;
  std::uint16_t m_last_seq = 0;
  bool m_stepped = false;
  Real m_last_t = 0;      // time stamp of the last step (s)
  Real m_last_ctl_t = 0;  // controller time of the last step (s)
  std::uint32_t m_last_tick = 0;
  static std::size_t seq_slot(std::uint16_t apid) {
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
  std::array<std::uint16_t, 4> m_seq{};  // one sequence count per APID we send
  Counters m_c;
};

// Static storage: the estimator's window is a few kB; keep it off the stack and the heap.
fl::FlowTable<Real> g_table;

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const int rc = parse_options(argc, argv, o); rc != 0) return rc;
  if (const int rc = load_table(o.table, g_table); rc != 0) return rc;

  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    std::perror("dosekit-flight: socket");
    return 4;
  }
  sockaddr_in self{};
  self.sin_family = AF_INET;
  self.sin_port = 0;
  self.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&self), sizeof self) != 0) {
    std::perror("dosekit-flight: bind 127.0.0.1");
    return 4;
  }
  sockaddr_in bench{};
  bench.sin_family = AF_INET;
  bench.sin_port = htons(static_cast<std::uint16_t>(o.bench_port));
  bench.sin_addr.s_addr = htonl(INADDR_LOOPBACK);

  static FlightSide side(o, fd, bench);
  if (const int rc = side.configure(g_table); rc != 0) return rc;
  side.send_hello();

  const double period_s = 1.0 / static_cast<double>(o.rate_hz);
  double last_rx = now_s();
  std::array<std::uint8_t, 2048> buf{};
  int rc = 0;
  for (;;) {
    // Realtime: wake after 3 silent periods to report stale data; lockstep: the bench's
    // clock drives everything, so just wait (bounded by idle-exit-s).
    const double wait_s = o.lockstep ? static_cast<double>(o.idle_exit_s) : 3.0 * period_s;
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(std::lround(wait_s * 1000.0)));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) {
      std::perror("dosekit-flight: poll");
      rc = 4;
      break;
    }
    const double now = now_s();
    if (r == 0) {
      if (now - last_rx >= static_cast<double>(o.idle_exit_s)) {
        std::fprintf(stderr, "dosekit-flight: bench silent for %.1f s, exiting\n", now - last_rx);
        rc = 3;
        break;
      }
      if (!o.lockstep) side.on_silence(now - last_rx);
      continue;
    }
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n =
        ::recvfrom(fd, buf.data(), buf.size(), MSG_TRUNC, reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) continue;
    // Only the bench's own address is listened to.
    if (from.sin_addr.s_addr != bench.sin_addr.s_addr || from.sin_port != bench.sin_port) continue;
    last_rx = now;
    const bool truncated = static_cast<std::size_t>(n) > buf.size();
    const std::size_t used = truncated ? buf.size() : static_cast<std::size_t>(n);
    if (!side.on_datagram(std::span<const std::uint8_t>(buf.data(), used), truncated)) break;
  }
  const Counters& c = side.counters();
  const auto& e = side.estimate();
  std::fprintf(
      stderr,
      "dosekit-flight: accepted %u frames, rejected %u (crc %u, malformed %u, apid %u, old/dup %u, "
      "payload %u), stale steps %u\n",
      c.accepted, c.rejected, c.bad_crc, c.malformed, c.unknown_apid, c.old_seq, c.bad_payload,
      c.stale_steps);
  std::fprintf(stderr,
               "dosekit-flight: estimator stale_input %u, implausible_input %u, other %u; time "
               "invalid %u, backwards %u, jumps %u, rebases %u; load frozen %u; controller "
               "rejected %u, holding steps %u; send failed %u\n",
               c.est_stale, c.est_implausible, c.est_other, e.time_invalid, e.time_backwards,
               e.time_jumps, e.time_rebases, c.load_frozen, c.ctl_rejected, c.ctl_holding_steps,
               c.send_failed);
  ::close(fd);
  return rc;
}
