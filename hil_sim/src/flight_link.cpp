// The two flight-side links of the bench (see flight_link.hpp).
#include "dosekit/hil/flight_link.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>

#include "../flight/table_csv.hpp"
#include "dosekit/flight/cobs.hpp"
#include "dosekit/flight/link_frames.hpp"
#include "dosekit/flight/space_packet.hpp"
#include "dosekit/hil/udp.hpp"

namespace dosekit::hil {
namespace fl = dosekit::flight;
namespace lk = dosekit::flight::link;

namespace {

using Clock = std::chrono::steady_clock;

int ms_left(Clock::time_point deadline) {
  return static_cast<int>(std::max<long long>(
      0, std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count()));
}

// Exact: the flight side parses back the same double (17 significant digits round-trip).
std::string exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

WaitOutcome poll_two(int fd, const FlightProcess& child, int timeout_ms) {
  pollfd fds[2] = {{fd, POLLIN, 0}, {child.pidfd(), POLLIN, 0}};
  const nfds_t n = child.pidfd() >= 0 ? 2 : 1;
  int r = 0;
  do {
    r = ::poll(fds, n, timeout_ms);
  } while (r < 0 && errno == EINTR);
  if (r < 0) throw LinkError(std::string("poll: ") + std::strerror(errno));
  if (r == 0) return WaitOutcome::timeout;
  if (fds[0].revents & (POLLIN | POLLHUP | POLLERR)) return WaitOutcome::datagram;
  return WaitOutcome::child_exited;
}

bool is_hello(const Bytes& b) {
  const std::array<std::uint16_t, 1> hello{lk::kApidHello};
  auto p = fl::decode_space_packet(b, hello);
  return p && lk::decode_hello(p->payload).has_value();
}

template <class Frame>
Bytes harness_packet(std::uint16_t apid, std::uint16_t seq, const Frame& f, std::size_t size) {
  Bytes payload(size);
  if (!fl::encode(f, payload)) throw LinkError("configuration frame encode failed");
  fl::SpacePacketHeader h;
  h.type = fl::PacketType::tc;
  h.apid = apid;
  h.seq_count = seq;
  Bytes out(fl::kPrimaryHeaderSize + size + fl::kCrcSize);
  if (!fl::encode_space_packet(h, payload, out)) throw LinkError("configuration packet encode");
  return out;
}

// ---- host: dosekit-flight over loopback UDP --------------------------------------------------

class UdpLink final : public FlightLink {
 public:
  UdpLink(const FlightLaunch& l, const fl::FlightLoopConfig& c)
      : m_child(l.flight_exe,
                {"--bench-port",
                 std::to_string(m_sock.port()),
                 "--table",
                 l.table_path,
                 "--dose-mass",
                 exact(c.dose_mass_kg),
                 "--rate-hz",
                 exact(c.rate_hz),
                 "--close-lead-s",
                 exact(c.close_lead_s),
                 "--mode",
                 c.lockstep ? "lockstep" : "realtime",
                 "--vibrator",
                 c.vibrator ? "on" : "off",
                 "--dose-timeout-s",
                 exact(c.dose_timeout_s),
                 "--invalid-close-ticks",
                 std::to_string(c.invalid_close_ticks),
                 "--load-frozen-ticks",
                 std::to_string(c.load_frozen_ticks)},
                l.log_path) {}

  std::string handshake(int timeout_ms) override {
    const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
    while (m_flight_port == 0) {
      const int left = ms_left(deadline);
      if (left <= 0) return "did not say hello within " + std::to_string(timeout_ms) + " ms";
      const auto w = poll_two(m_sock.fd(), m_child, left);
      if (w == WaitOutcome::child_exited) return "exited before saying hello";
      if (w == WaitOutcome::timeout) continue;
      auto d = m_sock.receive(0);
      if (d && is_hello(d->bytes)) m_flight_port = d->from_port;
    }
    return "";
  }
  std::size_t send_data(const Bytes& packet, FaultInjector& faults) override {
    std::size_t n = 0;
    for (const Bytes& b : faults.apply(packet)) {
      m_sock.send_to(m_flight_port, b);
      ++n;
    }
    return n;
  }
  void send_harness(const Bytes& packet) override { m_sock.send_to(m_flight_port, packet); }
  WaitOutcome wait(int timeout_ms) override { return poll_two(m_sock.fd(), m_child, timeout_ms); }
  std::optional<Bytes> receive() override {
    while (auto d = m_sock.receive(0)) {
      if (d->from_port == m_flight_port) return std::move(d->bytes);  // only the flight side
    }
    return std::nullopt;
  }
  FlightProcess& process() override { return m_child; }

 private:
  UdpSocket m_sock{0};
  FlightProcess m_child;
  std::uint16_t m_flight_port = 0;
};

// ---- cortex-m7: the image under qemu-system-arm, COBS frames on a byte stream ---------------
// uart: the board's UART0 on a unix-socket chardev that QEMU connects to at start-up.
// semihosting: FIFOs DIR/up (bench -> image) and DIR/down, opened here read-write (so neither
// side's open blocks and the image sees end of file only when the bench is gone) before QEMU
// starts; the image finds DIR on its semihosting command line (`--link-dir DIR`).

class SerialLink final : public FlightLink {
 public:
  SerialLink(const FlightLaunch& l, const fl::FlightLoopConfig& c)
      : m_config(config_packets(l, c)),
        m_link(l.pil_link),
        m_dir(make_dir()),
        m_listen(m_link == PilLink::uart ? listen_at(m_dir + "/uart0.sock") : -1),
        m_up(m_link == PilLink::semihosting ? open_fifo(m_dir + "/up") : -1),
        m_down(m_link == PilLink::semihosting ? open_fifo(m_dir + "/down") : -1),
        m_child(l.qemu, qemu_args(l, m_dir), l.log_path) {}
  ~SerialLink() override {
    m_child.kill_now();
    m_child.wait_for_exit(2000);
    for (const int fd : {m_fd, m_listen, m_up, m_down}) {
      if (fd >= 0) ::close(fd);
    }
    std::error_code ec;
    std::filesystem::remove_all(m_dir, ec);
  }
  SerialLink(const SerialLink&) = delete;
  SerialLink& operator=(const SerialLink&) = delete;

  std::string handshake(int timeout_ms) override {
    const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
    if (m_link == PilLink::uart) {
      // qemu connects its chardev to our socket at start-up.
      const auto w = poll_two(m_listen, m_child, timeout_ms);
      if (w == WaitOutcome::child_exited) return "exited before connecting its serial port";
      if (w == WaitOutcome::timeout) {
        return "did not connect its serial port within " + std::to_string(timeout_ms) + " ms";
      }
      m_fd = ::accept4(m_listen, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
      if (m_fd < 0) throw LinkError(std::string("accept: ") + std::strerror(errno));
      m_out = m_in = m_fd;
    } else {
      m_out = m_up;
      m_in = m_down;
    }
    for (const Bytes& p : m_config) send_harness(p);
    for (;;) {
      const int left = ms_left(deadline);
      if (left <= 0) return "did not say hello within " + std::to_string(timeout_ms) + " ms";
      const auto r = wait(left);
      if (r == WaitOutcome::child_exited) return "exited before saying hello";
      while (auto p = receive()) {
        if (is_hello(*p)) return "";
      }
    }
  }
  std::size_t send_data(const Bytes& packet, FaultInjector& faults) override {
    std::size_t n = 0;
    for (const Bytes& frame : faults.apply(frame_of(packet))) {
      write_all(frame);
      ++n;
    }
    return n;
  }
  void send_harness(const Bytes& packet) override { write_all(frame_of(packet)); }
  WaitOutcome wait(int timeout_ms) override {
    if (!m_packets.empty()) return WaitOutcome::datagram;
    if (m_eof) return WaitOutcome::child_exited;
    const auto w = poll_two(m_in, m_child, timeout_ms);
    if (w != WaitOutcome::datagram) return w;
    read_available();
    return m_eof && m_packets.empty() ? WaitOutcome::child_exited : WaitOutcome::datagram;
  }
  std::optional<Bytes> receive() override {
    if (m_packets.empty()) read_available();
    if (m_packets.empty()) return std::nullopt;
    Bytes p = std::move(m_packets.front());
    m_packets.pop_front();
    return p;
  }
  FlightProcess& process() override { return m_child; }

 private:
  // The configuration frame and the table chunks, from the reader dosekit-flight uses.
  static std::vector<Bytes> config_packets(const FlightLaunch& l, const fl::FlightLoopConfig& c) {
    char why[600];
    flight_host::TableCsv table;
    if (!flight_host::read_table_csv(l.table_path.c_str(), table, why, sizeof why)) {
      throw LinkError(why);
    }
    fl::FlightConfigFrame f;
    f.config = c;
    f.table_rows = static_cast<std::uint8_t>(table.rows);
    std::vector<Bytes> out;
    std::uint16_t seq = 0;
    out.push_back(harness_packet(fl::kApidFlightConfig, seq++, f, fl::kFlightConfigFrameSize));
    for (std::size_t first = 0; first < table.rows; first += fl::FlightTableChunk::kRows) {
      fl::FlightTableChunk t;
      t.first = static_cast<std::uint8_t>(first);
      t.count =
          static_cast<std::uint8_t>(std::min(fl::FlightTableChunk::kRows, table.rows - first));
      for (std::size_t i = 0; i < t.count; ++i) {
        t.g_m_s2[i] = table.g_m_s2[first + i];
        t.rate_kg_s[i] = table.rate_kg_s[first + i];
      }
      out.push_back(harness_packet(fl::kApidFlightTable, seq++, t, fl::kFlightTableChunkSize));
    }
    return out;
  }
  static std::vector<std::string> qemu_args(const FlightLaunch& l, const std::string& dir) {
    std::vector<std::string> a = {"-M",         "mps2-an500", "-cpu", "cortex-m7",
                                  "-nographic", "-monitor",   "none"};
    if (l.pil_link == PilLink::uart) {
      a.insert(a.end(),
               {"-semihosting-config", "enable=on,target=native", "-chardev",
                "socket,id=uart0,path=" + dir + "/uart0.sock", "-serial", "chardev:uart0"});
    } else {
      // QEMU joins the arg= words with spaces into the image's SYS_GET_CMDLINE.
      a.insert(a.end(), {"-semihosting-config",
                         "enable=on,target=native,arg=dosekit-flight-m7,arg=--link-dir,arg=" + dir,
                         "-serial", "null"});
    }
    a.push_back("-kernel");
    a.push_back(l.flight_image);
    return a;
  }
  static int open_fifo(const std::string& path) {
    if (::mkfifo(path.c_str(), 0600) != 0) {
      throw LinkError("mkfifo " + path + ": " + std::strerror(errno));
    }
    const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) throw LinkError("open " + path + ": " + std::strerror(errno));
    return fd;
  }
  static std::string make_dir() {
    char tmpl[] = "/tmp/dosekit-pil-XXXXXX";
    if (::mkdtemp(tmpl) == nullptr)
      throw LinkError(std::string("mkdtemp: ") + std::strerror(errno));
    return tmpl;
  }
  static int listen_at(const std::string& path) {
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    if (path.size() >= sizeof a.sun_path) throw LinkError("socket path too long: " + path);
    std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
    const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) throw LinkError(std::string("socket: ") + std::strerror(errno));
    if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0 || ::listen(fd, 1) != 0) {
      const std::string why = std::strerror(errno);
      ::close(fd);
      throw LinkError("bind/listen " + path + ": " + why);
    }
    return fd;
  }
  static Bytes frame_of(const Bytes& packet) {
    Bytes frame(fl::cobs::max_frame_size(packet.size()));
    const auto n = fl::cobs::encode_frame(packet, frame);
    if (!n) throw LinkError("COBS frame encode failed");
    frame.resize(*n);
    return frame;
  }
  void write_all(const Bytes& b) {
    std::size_t done = 0;
    while (done < b.size()) {
      const ssize_t n =
          m_link == PilLink::uart
              ? ::send(m_out, b.data() + done, b.size() - done, MSG_NOSIGNAL)
              : ::write(m_out, b.data() + done, b.size() - done);  // never EPIPE: we read too
      if (n > 0) {
        done += static_cast<std::size_t>(n);
      } else if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
        pollfd p{m_out, POLLOUT, 0};
        ::poll(&p, 1, 100);  // the emulator drains its side; bounded by the run's time-outs
        if (m_child.exited()) return;
      } else {
        return;  // the emulator is gone: the next wait() reports it
      }
    }
  }
  void read_available() {
    std::array<std::uint8_t, 4096> buf{};
    for (;;) {
      const ssize_t n = ::read(m_in, buf.data(), buf.size());
      if (n == 0) {
        m_eof = true;
        return;
      }
      if (n < 0) {
        if (errno == EINTR) continue;
        if (errno != EAGAIN) m_eof = true;
        return;
      }
      for (ssize_t i = 0; i < n; ++i) {
        if (m_rx.push(buf[static_cast<std::size_t>(i)]) == fl::cobs::DeframeEvent::packet) {
          const auto p = m_rx.packet();
          m_packets.emplace_back(p.begin(), p.end());
        }
      }
    }
  }

  std::vector<Bytes> m_config;  // before the child: a bad table throws before QEMU starts
  PilLink m_link;
  std::string m_dir;
  int m_listen = -1;  // uart
  int m_up = -1;      // semihosting: bench -> image
  int m_down = -1;    // semihosting: image -> bench
  FlightProcess m_child;
  int m_fd = -1;  // uart: the accepted connection
  int m_out = -1, m_in = -1;
  bool m_eof = false;
  fl::cobs::Deframer<512> m_rx;
  std::deque<Bytes> m_packets;
};

}  // namespace

const char* to_string(FlightTarget t) {
  return t == FlightTarget::host ? "host" : "cortex-m7";
}

const char* to_string(PilLink l) {
  return l == PilLink::uart ? "uart" : "semihosting";
}

std::unique_ptr<FlightLink> start_flight_link(const FlightLaunch& l,
                                              const fl::FlightLoopConfig& c) {
  if (l.target == FlightTarget::host) return std::make_unique<UdpLink>(l, c);
  return std::make_unique<SerialLink>(l, c);
}

std::string find_on_path(const std::string& name) {
  namespace fs = std::filesystem;
  if (name.find('/') != std::string::npos) return name;
  const char* path = std::getenv("PATH");
  std::string p = path != nullptr ? path : "/usr/bin:/bin";
  for (std::size_t start = 0; start <= p.size();) {
    const std::size_t end = std::min(p.find(':', start), p.size());
    const fs::path cand = fs::path(p.substr(start, end - start)) / name;
    if (end > start && ::access(cand.c_str(), X_OK) == 0) return cand.string();
    start = end + 1;
  }
  return "";
}

std::string find_qemu_system_arm() {
  if (const char* env = std::getenv("DOSEKIT_QEMU"); env != nullptr && *env != '\0') return env;
  return find_on_path("qemu-system-arm");
}

std::string default_flight_image_path() {
#ifdef DOSEKIT_SOURCE_DIR
  return std::string(DOSEKIT_SOURCE_DIR) +
         "/build/cross-arm-none-eabi/tests/flightlib/baremetal/dosekit-flight-m7.elf";
#else
  return "dosekit-flight-m7.elf";
#endif
}

std::string find_flight_image() {
  std::error_code ec;
  if (const char* env = std::getenv("DOSEKIT_FLIGHT_IMAGE"); env != nullptr && *env != '\0') {
    return std::filesystem::exists(env, ec) ? env : "";
  }
  const std::string d = default_flight_image_path();
  return std::filesystem::exists(d, ec) ? d : "";
}

}  // namespace dosekit::hil
