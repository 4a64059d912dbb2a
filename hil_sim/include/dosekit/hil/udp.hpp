// A UDP socket bound to 127.0.0.1 (the bench never talks beyond loopback), with receive
// time-outs through poll(2). Bench side only (may throw).
#pragma once

#include <netinet/in.h>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <vector>

namespace dosekit::hil {

class LinkError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class UdpSocket {
 public:
  /// Binds 127.0.0.1:port (0 = any free port). Throws LinkError.
  explicit UdpSocket(std::uint16_t port = 0);
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  [[nodiscard]] std::uint16_t port() const { return m_port; }
  /// Sends one datagram to 127.0.0.1:port. Throws LinkError on failure.
  void send_to(std::uint16_t port, const std::vector<std::uint8_t>& bytes);
  struct Datagram {
    std::vector<std::uint8_t> bytes;
    std::uint16_t from_port = 0;
  };
  /// Waits up to timeout_ms (0 = just look) for one datagram from loopback.
  [[nodiscard]] std::optional<Datagram> receive(int timeout_ms);
  [[nodiscard]] int fd() const { return m_fd; }

 private:
  int m_fd = -1;
  std::uint16_t m_port = 0;
};

}  // namespace dosekit::hil
