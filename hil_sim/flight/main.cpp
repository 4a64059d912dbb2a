// dosekit-flight: the flight side of the HIL link as a host process. Links flightlib only (CMake
// and tests/hil_sim/test_flight_link.cpp check it). Receives CCSDS sensor frames over UDP on
// 127.0.0.1 and hands each datagram to flightlib's FlightLoop (flight_loop.hpp: validation,
// DoseEstimator, DoseController, telemetry and commands), the per-tick code the Cortex-M7 image
// (m7_main.cpp) runs too; this file is its UDP transport, command line and table file.
// Flight-style: no heap after start-up, no exceptions; a datagram that cannot be sent is
// counted; the counts are printed at exit.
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

#include "dosekit/flight/flight_loop.hpp"
#include "table_csv.hpp"

namespace {

namespace fl = dosekit::flight;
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

// Reads the ground table CSV (g_m_s2,mass_rate_kg_s,...): first two columns.
int load_table(const char* path, dosekit::flight_host::TableCsv& table) {
  char why[600];
  if (!dosekit::flight_host::read_table_csv(path, table, why, sizeof why)) {
    std::fprintf(stderr, "dosekit-flight: %s\n", why);
    return 2;
  }
  return 0;
}

fl::FlightLoopConfig loop_config(const Options& o) {
  fl::FlightLoopConfig c;
  c.dose_mass_kg = o.dose_mass_kg;
  c.rate_hz = o.rate_hz;
  c.close_lead_s = o.close_lead_s;
  c.mass_sigma_kg = o.mass_sigma_kg;
  c.jam_window_s = o.jam_window_s;
  c.dose_timeout_s = o.dose_timeout_s;
  c.max_time_step_s = o.max_time_step_s;
  c.invalid_close_ticks = static_cast<std::uint16_t>(o.invalid_close_ticks);
  c.load_frozen_ticks = static_cast<std::uint16_t>(o.load_frozen_ticks);
  c.vibrator = o.vibrator;
  c.lockstep = o.lockstep;
  return c;
}

// Puts every packet of the outbox on the wire, in order.
void flush(int fd, const sockaddr_in& bench, fl::PacketOutbox& out, fl::FlightLoop<Real>& loop) {
  for (std::size_t i = 0; i < out.size(); ++i) {
    const auto p = out[i];
    if (::sendto(fd, p.data(), p.size(), 0, reinterpret_cast<const sockaddr*>(&bench),
                 sizeof bench) != static_cast<ssize_t>(p.size())) {
      loop.on_send_failed();  // loopback UDP: only a full socket buffer or a closed bench
    }
  }
  out.clear();
}

double now_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Static storage: the table and the estimator are a few kB; keep them off the stack and the heap.
dosekit::flight_host::TableCsv g_table;
fl::FlightLoop<Real> g_loop;
fl::PacketOutbox g_out;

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

  if (const auto s = g_loop.configure(
          loop_config(o), std::span<const double>(g_table.g_m_s2.data(), g_table.rows),
          std::span<const double>(g_table.rate_kg_s.data(), g_table.rows));
      s != fl::Status::ok) {
    std::fprintf(stderr, "dosekit-flight: configuration or table rejected: %s\n", fl::to_string(s));
    return 2;
  }
  g_loop.hello(g_out);
  flush(fd, bench, g_out, g_loop);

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
      if (!o.lockstep) {
        g_loop.on_silence(now - last_rx, g_out);
        flush(fd, bench, g_out, g_loop);
      }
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
    const bool more =
        g_loop.on_packet(std::span<const std::uint8_t>(buf.data(), used), truncated, g_out);
    flush(fd, bench, g_out, g_loop);
    if (!more) break;
  }
  const fl::FlightLoopCounters& c = g_loop.counters();
  const auto& e = g_loop.estimate();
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
