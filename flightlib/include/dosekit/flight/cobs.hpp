// Framing of CCSDS Space Packets on a byte stream (a serial line): COBS, Consistent Overhead
// Byte Stuffing (S. Cheshire, M. Baker, IEEE/ACM Trans. Networking 7(2), 1999). A frame is
// 0x00, COBS(packet), 0x00: the encoded packet holds no 0x00, so every 0x00 on the line is a
// frame boundary and a receiver that lost or garbled bytes is back in step at the next one.
// The leading delimiter keeps a frame whose trailing delimiter was corrupted from swallowing
// the next one. The packet's own CRC (space_packet.hpp) judges the content; COBS adds at most
// one byte per 254 plus the code byte. Context: any (pure functions, fixed buffers, no heap).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "dosekit/flight/status.hpp"

namespace dosekit::flight::cobs {

inline constexpr std::uint8_t kDelimiter = 0x00;

/// Largest COBS encoding of n bytes: one code byte per started block of 254, plus one.
[[nodiscard]] constexpr std::size_t max_encoded_size(std::size_t n) noexcept {
  return n + n / 254 + 1;
}
/// Largest frame (both delimiters included) of an n-byte packet.
[[nodiscard]] constexpr std::size_t max_frame_size(std::size_t n) noexcept {
  return max_encoded_size(n) + 2;
}

/// COBS-encodes `in` into `out` (no delimiters); returns the bytes written, or
/// buffer_too_small when out is shorter than max_encoded_size(in.size()).
[[nodiscard]] Result<std::size_t> encode(std::span<const std::uint8_t> in,
                                         std::span<std::uint8_t> out) noexcept;
/// Writes 0x00, COBS(packet), 0x00 into `out`; returns the bytes written, or buffer_too_small.
[[nodiscard]] Result<std::size_t> encode_frame(std::span<const std::uint8_t> packet,
                                               std::span<std::uint8_t> out) noexcept;
/// Decodes one COBS block sequence (no delimiters) into `out` (may be `in` itself: the output
/// never overtakes the input). Errors: malformed (a 0x00 inside, a block running past the end,
/// an empty input), buffer_too_small.
[[nodiscard]] Result<std::size_t> decode(std::span<const std::uint8_t> in,
                                         std::span<std::uint8_t> out) noexcept;

/// What one received byte completed.
enum class DeframeEvent : std::uint8_t {
  none,      ///< inside a frame, or an empty frame (two delimiters in a row)
  packet,    ///< a frame decoded: packet() holds it until the next push()
  malformed  ///< a frame that was not valid COBS, or longer than the capacity: dropped
};

/// Receive side: push() the bytes of the line one at a time. Frames are decoded in place in a
/// fixed buffer of `Capacity` encoded bytes; an over-long frame is discarded up to the next
/// delimiter (reported once, at that delimiter).
template <std::size_t Capacity>
class Deframer {
 public:
  [[nodiscard]] DeframeEvent push(std::uint8_t byte) noexcept {
    if (byte != kDelimiter) {
      if (m_len < Capacity) {
        m_buf[m_len] = byte;
      } else {
        m_overflow = true;
      }
      if (m_len <= Capacity) ++m_len;  // saturates at Capacity + 1 (= overflowed)
      return DeframeEvent::none;
    }
    const std::size_t len = m_len;
    const bool overflow = m_overflow;
    m_len = 0;
    m_overflow = false;
    m_packet_len = 0;
    if (len == 0) return DeframeEvent::none;
    if (overflow) return DeframeEvent::malformed;
    const std::span<std::uint8_t> raw(m_buf.data(), len);
    const auto n = decode(raw, raw);
    if (!n) return DeframeEvent::malformed;
    m_packet_len = *n;
    return DeframeEvent::packet;
  }
  /// The packet of the last push() that returned `packet` (empty otherwise).
  [[nodiscard]] std::span<const std::uint8_t> packet() const noexcept {
    return std::span<const std::uint8_t>(m_buf.data(), m_packet_len);
  }

 private:
  std::array<std::uint8_t, Capacity> m_buf{};
  std::size_t m_len = 0;
  std::size_t m_packet_len = 0;
  bool m_overflow = false;
};

}  // namespace dosekit::flight::cobs
