// Loopback UDP socket (see udp.hpp).
#include "dosekit/hil/udp.hpp"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace dosekit::hil {
namespace {
sockaddr_in loopback(std::uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}
std::string err(const char* what) {
  return std::string(what) + ": " + std::strerror(errno);
}
}  // namespace

UdpSocket::UdpSocket(std::uint16_t port) {
  m_fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (m_fd < 0) throw LinkError(err("socket"));
  sockaddr_in a = loopback(port);
  if (::bind(m_fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    const std::string e = err("bind 127.0.0.1");
    ::close(m_fd);
    throw LinkError(e);
  }
  socklen_t len = sizeof a;
  if (::getsockname(m_fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    const std::string e = err("getsockname");
    ::close(m_fd);
    throw LinkError(e);
  }
  m_port = ntohs(a.sin_port);
  // A large receive buffer: a lockstep step sends a handful of datagrams, a realtime run may
  // queue a few hundred while the reader is busy.
  int rcvbuf = 1 << 20;
  (void)::setsockopt(m_fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
}

UdpSocket::~UdpSocket() {
  if (m_fd >= 0) ::close(m_fd);
}

void UdpSocket::send_to(std::uint16_t port, const std::vector<std::uint8_t>& bytes) {
  sockaddr_in a = loopback(port);
  const ssize_t n =
      ::sendto(m_fd, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&a), sizeof a);
  if (n < 0 || static_cast<std::size_t>(n) != bytes.size()) throw LinkError(err("sendto"));
}

std::optional<UdpSocket::Datagram> UdpSocket::receive(int timeout_ms) {
  while (true) {
    pollfd p{m_fd, POLLIN, 0};
    const int r = ::poll(&p, 1, timeout_ms);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw LinkError(err("poll"));
    if (r == 0) return std::nullopt;
    std::uint8_t buf[2048];
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n =
        ::recvfrom(m_fd, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n < 0) throw LinkError(err("recvfrom"));
    // Loopback only: anything else is ignored (cannot happen with a 127.0.0.1 bind).
    if (from.sin_addr.s_addr != htonl(INADDR_LOOPBACK)) continue;
    Datagram d;
    d.bytes.assign(buf, buf + n);
    d.from_port = ntohs(from.sin_port);
    return d;
  }
}

}  // namespace dosekit::hil
