// dosekit-flight-m7: the flight side of the HIL link as a bare-metal Cortex-M7 image (QEMU
// MPS2-AN500; start-up, linker script and semihosting from tests/baremetal/). It runs the same
// per-tick code as the host process dosekit-flight, flightlib's FlightLoop (flight_loop.hpp),
// with a serial line for transport: CCSDS packets framed with COBS (cobs.hpp) on the CMSDK
// UART0 (cmsdk_uart.hpp). No heap, no exceptions; all state is static.
//
// The same COBS byte stream can instead go through two host FIFOs by semihosting, a buffer per
// call (`--link-dir DIR` on the semihosting command line: DIR/up is read, DIR/down written):
// the bench's fast link, since QEMU's CMSDK UART moves one byte per emulator round trip
// (docs/hil.md, "Processor in the loop"). Only the transport differs; the loop is the same.
//
// 1. Configuration: the bench sends a FlightConfigFrame and the flow table in
//    FlightTableChunk packets; a configuration FlightLoop::configure rejects ends the run with
//    exit status 2 (semihosting) and the reason on the console.
// 2. Hello, then the main loop: every byte from the UART goes to the deframer; each complete
//    packet goes to FlightLoop::on_packet, and the packets it produces (on a clock tick: the
//    telemetry, the actuator command and the step-done) go out framed, in order. The loop's
//    rate is the bench's clock ticks (lockstep): the image has no timer of its own.
// 3. The bench's shutdown clock ends the run: the counters go to the console, exit status 0.
#include <array>
#include <cstdint>
#include <span>

#include "cmsdk_uart.hpp"
#include "dosekit/flight/cobs.hpp"
#include "dosekit/flight/flight_loop.hpp"
#include "semihosting.hpp"

namespace {

namespace fl = dosekit::flight;
namespace sh = dosekit::baremetal;
using Real = double;

constexpr dosekit::m7::CmsdkUart kUart(dosekit::m7::CmsdkUart::kUart0Base,
                                       dosekit::m7::CmsdkUart::kUart0RxIrq);
// 25 MHz peripheral clock / 115200 Bd (the MPS2 FPGA images' APB clock).
constexpr std::uint32_t kBaudDiv = 25'000'000U / 115'200U;

// The longest packet the bench sends is a table chunk; twice its COBS frame leaves room.
constexpr std::size_t kMaxInPacket =
    fl::kPrimaryHeaderSize + fl::kFlightTableChunkSize + fl::kCrcSize;
fl::cobs::Deframer<2 * fl::cobs::max_encoded_size(kMaxInPacket)> g_rx;
fl::FlightLoop<Real> g_loop;
fl::PacketOutbox g_out;
std::array<double, fl::kMaxTablePoints> g_table_g{}, g_table_rate{};

// The byte stream to the bench: UART0 a byte at a time, or the semihosting FIFOs a buffer at a
// time (g_up >= 0).
int g_up = -1, g_down = -1;
std::array<std::uint8_t, 512> g_in{};
std::size_t g_in_at = 0, g_in_end = 0;
std::array<std::uint8_t,
           fl::PacketOutbox::kCapacity * fl::cobs::max_frame_size(fl::kMaxFlightPacketSize)>
    g_frames{};

[[noreturn]] void line_closed() {
  sh::write("dosekit-flight-m7: the bench closed the line\n");
  sh::exit(3);
}

std::uint8_t get_byte() {
  if (g_up < 0) return kUart.read();
  if (g_in_at == g_in_end) {
    const long n = sh::read(g_up, g_in.data(), static_cast<std::uint32_t>(g_in.size()));
    if (n <= 0) line_closed();
    g_in_at = 0;
    g_in_end = static_cast<std::size_t>(n);
  }
  return g_in[g_in_at++];
}

// Frames the outbox's packets in order; one write for the FIFO link.
void flush() {
  std::size_t used = 0;
  for (std::size_t i = 0; i < g_out.size(); ++i) {
    const auto n =
        fl::cobs::encode_frame(g_out[i], std::span<std::uint8_t>(g_frames).subspan(used));
    if (!n) {
      g_loop.on_send_failed();
      continue;
    }
    used += *n;
  }
  g_out.clear();
  if (g_down < 0) {
    for (std::size_t i = 0; i < used; ++i) kUart.write(g_frames[i]);
  } else if (used > 0 &&
             !sh::write_bytes(g_down, g_frames.data(), static_cast<std::uint32_t>(used))) {
    line_closed();
  }
}

// `--link-dir DIR` on the semihosting command line opens DIR/up and DIR/down; without it the
// UART is the line. False when the directory is named but its FIFOs do not open.
bool open_line() {
  static constexpr char kFlag[] = "--link-dir ";
  std::array<char, 256> cmd{};
  if (!sh::command_line(cmd.data(), static_cast<std::uint32_t>(cmd.size()))) return true;
  const char* at = nullptr;
  for (std::size_t i = 0; cmd[i] != '\0' && at == nullptr; ++i) {
    std::size_t k = 0;
    while (kFlag[k] != '\0' && cmd[i + k] == kFlag[k]) ++k;
    if (kFlag[k] == '\0') at = &cmd[i + k];
  }
  if (at == nullptr) return true;
  std::array<char, 256> path{};
  std::size_t n = 0;
  while (at[n] != '\0' && at[n] != ' ' && n + 6 < path.size()) {
    path[n] = at[n];
    ++n;
  }
  if (at[n] != '\0' && at[n] != ' ') return false;  // no room for DIR + "/down"
  const auto open_in_dir = [&](const char* leaf, std::uint32_t mode) {
    std::size_t k = 0;
    for (; leaf[k] != '\0'; ++k) path[n + k] = leaf[k];
    path[n + k] = '\0';
    return sh::open(path.data(), mode);
  };
  g_up = open_in_dir("/up", sh::kOpenReadBinary);
  g_down = open_in_dir("/down", sh::kOpenWriteBinary);
  return g_up >= 0 && g_down >= 0;
}

void print(const char* label, std::uint32_t v) {
  sh::write(label);
  sh::write_unsigned(v);
}

// Receives the configuration and the table (harness APIDs; anything else is ignored until
// then). Returns the configure status.
fl::Status receive_configuration() {
  static constexpr std::array<std::uint16_t, 2> apids{fl::kApidFlightConfig, fl::kApidFlightTable};
  fl::FlightConfigFrame cfg{};
  bool have_cfg = false;
  std::uint64_t rows_seen = 0;  // bit i: table row i received
  for (;;) {
    if (g_rx.push(get_byte()) != fl::cobs::DeframeEvent::packet) continue;
    const auto d = fl::decode_space_packet(g_rx.packet(), apids);
    if (!d) continue;
    if (d->header.apid == fl::kApidFlightConfig) {
      if (const auto c = fl::decode_flight_config(d->payload)) {
        cfg = *c;
        have_cfg = true;
      }
    } else if (const auto t = fl::decode_flight_table_chunk(d->payload)) {
      for (std::size_t i = 0; i < t->count; ++i) {
        g_table_g[t->first + i] = t->g_m_s2[i];
        g_table_rate[t->first + i] = t->rate_kg_s[i];
        rows_seen |= std::uint64_t{1} << (t->first + i);
      }
    }
    if (!have_cfg) continue;
    const std::uint64_t all =
        cfg.table_rows >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << cfg.table_rows) - 1U;
    if ((rows_seen & all) != all) continue;
    if (!cfg.config.lockstep) return fl::Status::invalid_parameter;  // no timer: lockstep only
    return g_loop.configure(cfg.config, std::span<const double>(g_table_g.data(), cfg.table_rows),
                            std::span<const double>(g_table_rate.data(), cfg.table_rows));
  }
}

}  // namespace

int main() {
  kUart.init(kBaudDiv);
  if (!open_line()) {
    sh::write("dosekit-flight-m7: the link directory's FIFOs up and down did not open\n");
    return 2;
  }
  if (const fl::Status s = receive_configuration(); s != fl::Status::ok) {
    sh::write("dosekit-flight-m7: configuration or table rejected: ");
    sh::write(fl::to_string(s));
    sh::write("\n");
    return 2;
  }
  g_loop.hello(g_out);
  flush();
  for (;;) {
    const fl::cobs::DeframeEvent ev = g_rx.push(get_byte());
    if (ev == fl::cobs::DeframeEvent::malformed) {
      g_loop.on_malformed_frame();
      continue;
    }
    if (ev != fl::cobs::DeframeEvent::packet) continue;
    const bool more = g_loop.on_packet(g_rx.packet(), false, g_out);
    flush();
    if (!more) break;
  }
  const fl::FlightLoopCounters& c = g_loop.counters();
  const auto& e = g_loop.estimate();
  print("dosekit-flight-m7: accepted ", c.accepted);
  print(" frames, rejected ", c.rejected);
  print(" (crc ", c.bad_crc);
  print(", malformed ", c.malformed);
  print(", apid ", c.unknown_apid);
  print(", old/dup ", c.old_seq);
  print(", payload ", c.bad_payload);
  print("), stale steps ", c.stale_steps);
  print("\ndosekit-flight-m7: estimator stale_input ", c.est_stale);
  print(", implausible_input ", c.est_implausible);
  print(", other ", c.est_other);
  print("; time invalid ", e.time_invalid);
  print(", backwards ", e.time_backwards);
  print(", jumps ", e.time_jumps);
  print(", rebases ", e.time_rebases);
  print("; load frozen ", c.load_frozen);
  print("; controller rejected ", c.ctl_rejected);
  print(", holding steps ", c.ctl_holding_steps);
  print("; send failed ", c.send_failed);
  sh::write("\n");
  return 0;
}
