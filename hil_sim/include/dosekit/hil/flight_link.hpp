// The bench's end of the link to the flight side, one interface for both targets:
//  - host: dosekit-flight as a child process, one CCSDS packet per UDP datagram on loopback;
//  - cortex-m7: qemu-system-arm (MPS2-AN500) running the dosekit-flight-m7 image, packets
//    framed with COBS (flightlib's cobs.hpp) on a byte stream: the board's UART0 on a
//    unix-socket chardev (PilLink::uart), or two FIFOs the image reads and writes a buffer at
//    a time by semihosting (PilLink::semihosting: the same bytes, without the UART model's
//    per-byte cost). The image gets its configuration and table over the line before its
//    hello.
// Faults: send_data() passes a data packet through the bench-to-flight injector. On UDP the
// injector sees the datagram; on the serial line it sees the COBS frame, so a corrupted byte
// can hit a delimiter or a code byte and the flight side's deframer must resynchronise.
// Bench side only (may throw LinkError).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dosekit/flight/flight_loop.hpp"
#include "dosekit/hil/faults.hpp"
#include "dosekit/hil/flight_process.hpp"

namespace dosekit::hil {

enum class FlightTarget { host, cortex_m7 };
[[nodiscard]] const char* to_string(FlightTarget t);

/// The cortex-m7 target's byte stream (docs/hil.md, "Processor in the loop").
enum class PilLink { uart, semihosting };
[[nodiscard]] const char* to_string(PilLink l);

enum class WaitOutcome { datagram, timeout, child_exited };

class FlightLink {
 public:
  virtual ~FlightLink() = default;
  /// Waits (up to the time-out) for the flight side's hello. "" on success, else why not.
  [[nodiscard]] virtual std::string handshake(int timeout_ms) = 0;
  /// A data packet, through `faults` (0, 1 or more copies go on the wire). Returns the number
  /// of datagrams / frames written.
  virtual std::size_t send_data(const Bytes& packet, FaultInjector& faults) = 0;
  /// A harness packet (clock, configuration): never faulted.
  virtual void send_harness(const Bytes& packet) = 0;
  /// Waits up to timeout_ms for input (0 = just look).
  [[nodiscard]] virtual WaitOutcome wait(int timeout_ms) = 0;
  /// The next packet received, if one is complete (non-blocking).
  [[nodiscard]] virtual std::optional<Bytes> receive() = 0;
  [[nodiscard]] virtual FlightProcess& process() = 0;
};

/// What starting a flight side needs besides the FlightLoopConfig.
struct FlightLaunch {
  FlightTarget target = FlightTarget::host;
  std::string flight_exe;    ///< host: dosekit-flight
  std::string table_path;    ///< host: passed as --table; cortex-m7: read and sent as doubles
  std::string qemu;          ///< cortex-m7: qemu-system-arm
  std::string flight_image;  ///< cortex-m7: dosekit-flight-m7.elf
  PilLink pil_link = PilLink::uart;  ///< cortex-m7: the line to the image
  std::string log_path;              ///< child stdout/stderr ("" = /dev/null)
};

/// Starts the flight side. Throws LinkError when it cannot be started (sockets, the table).
[[nodiscard]] std::unique_ptr<FlightLink> start_flight_link(const FlightLaunch& launch,
                                                            const flight::FlightLoopConfig& c);

/// qemu-system-arm: $DOSEKIT_QEMU, else the first on $PATH. "" if none.
[[nodiscard]] std::string find_qemu_system_arm();
/// `name` itself when it holds a '/', else the first executable of that name on PATH ("" when
/// there is none), as a shell would find it.
[[nodiscard]] std::string find_on_path(const std::string& name);
/// dosekit-flight-m7.elf: $DOSEKIT_FLIGHT_IMAGE, else the cross-arm-none-eabi build tree of
/// the source tree this bench was built from. "" if none exists.
[[nodiscard]] std::string find_flight_image();
/// Where find_flight_image() looks in the build tree (for messages).
[[nodiscard]] std::string default_flight_image_path();

}  // namespace dosekit::hil
