// CCSDS Space Packet codec (CCSDS 133.0-B-2 primary header) with a CRC-16-CCITT trailer, for
// the flight side of the HIL link; plus big-endian field helpers to lay out payloads.
// Encode and decode work in caller-provided buffers: no heap, no exceptions, never an access
// outside the given spans. Context: any task (pure functions); not an ISR concern.
//
// Wire layout (all big-endian):
//   octet 0-1: version(3) | type(1) | sec_hdr(1) | apid(11)
//   octet 2-3: seq_flags(2) | seq_count(14)
//   octet 4-5: data_length = (octets in the data field) - 1, data field = payload + 2 CRC octets
//   payload, then CRC-16-CCITT over header and payload.
//
// What the HIL link allows (kHilLinkRules, the decoder's default): one whole packet per UDP
// datagram, so the sequence flags are always 3 ("unsegmented"; 0, 1, 2 mark continuation,
// first and last segments, which this link never sends), and no secondary header (flag 0:
// tick and time travel in the payload, link_frames.hpp). A packet breaking either rule is
// malformed for the link, even with a good CRC. kAnyHeader accepts every CCSDS value (tools).
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>

#include "dosekit/flight/crc16.hpp"
#include "dosekit/flight/status.hpp"

namespace dosekit::flight {

enum class PacketType : std::uint8_t { tm = 0, tc = 1 };

struct SpacePacketHeader {
  std::uint8_t version = 0;  ///< 3 bits, must be 0
  PacketType type = PacketType::tm;
  bool sec_hdr = false;
  std::uint16_t apid = 0;       ///< 11 bits
  std::uint8_t seq_flags = 3;   ///< 2 bits, 3 = unsegmented
  std::uint16_t seq_count = 0;  ///< 14 bits
  std::uint16_t data_length =
      0;  ///< octets in the data field - 1 (payload + 2 CRC - 1); set by encode
};

inline constexpr std::size_t kPrimaryHeaderSize = 6, kCrcSize = 2;
inline constexpr std::uint16_t kMaxApid = 0x7FF;
inline constexpr std::uint16_t kMaxSeqCount = 0x3FFF;
/// Largest payload: the 16-bit length field covers payload + CRC - 1 <= 65535.
inline constexpr std::size_t kMaxPayloadSize = 65536 - kCrcSize;

/// What a link allows in the two primary-header fields the codec does not interpret.
struct LinkRules {
  bool segments_allowed = false;  ///< sequence flags 0, 1, 2 (segments) besides 3
  bool sec_hdr_allowed = false;   ///< the secondary-header flag set
};
inline constexpr LinkRules kHilLinkRules{};  ///< the HIL link: unsegmented, no secondary header
inline constexpr LinkRules kAnyHeader{true, true};

struct DecodedPacket {
  SpacePacketHeader header;
  std::span<const std::uint8_t> payload;  ///< without CRC; points into the decoded buffer
};

/// CRC-16-CCITT (poly 0x1021, init 0xFFFF, no reflection, no xor-out); see crc16.hpp.
/// (Declared in crc16.hpp; repeated here for the reader of the agreed API.)
[[nodiscard]] std::uint16_t crc16_ccitt(std::span<const std::uint8_t> data,
                                        std::uint16_t init) noexcept;

/// Unpacks the six primary-header octets (no validation: every bit pattern is a header).
[[nodiscard]] SpacePacketHeader parse_primary_header(
    std::span<const std::uint8_t, kPrimaryHeaderSize> in) noexcept;

/// Writes header + payload + CRC (over header and payload, big-endian) into out; returns bytes
/// written. Errors: invalid_parameter (version != 0, apid > 0x7FF, seq_flags > 3,
/// seq_count > 0x3FFF, payload longer than kMaxPayloadSize), buffer_too_small.
/// h.data_length is ignored: encode computes it.
[[nodiscard]] Result<std::size_t> encode_space_packet(const SpacePacketHeader& h,
                                                      std::span<const std::uint8_t> payload,
                                                      std::span<std::uint8_t> out) noexcept;

/// accepted_apids empty = accept any APID. Errors, checked in this order: malformed (shorter
/// than header + CRC, version != 0, length field disagrees with the buffer size), bad_crc,
/// malformed (sequence flags or secondary-header flag that `rules` do not allow), unknown_apid.
/// Never reads out of bounds; the payload span points into `in`.
[[nodiscard]] Result<DecodedPacket> decode_space_packet(
    std::span<const std::uint8_t> in, std::span<const std::uint16_t> accepted_apids = {},
    LinkRules rules = kHilLinkRules) noexcept;

/// True when the header's sequence flags and secondary-header flag are what `rules` allow.
[[nodiscard]] constexpr bool header_allowed(const SpacePacketHeader& h, LinkRules rules) noexcept {
  return (rules.segments_allowed || h.seq_flags == 3) && (rules.sec_hdr_allowed || !h.sec_hdr);
}

// ---- Big-endian payload fields ------------------------------------------------------------
// Fixed-extent forms cannot go out of bounds (the extent is checked at compile time).

constexpr void put_u16_be(std::span<std::uint8_t, 2> out, std::uint16_t v) noexcept {
  out[0] = static_cast<std::uint8_t>(v >> 8);
  out[1] = static_cast<std::uint8_t>(v);
}
constexpr void put_u32_be(std::span<std::uint8_t, 4> out, std::uint32_t v) noexcept {
  for (std::size_t i = 0; i < 4; ++i) out[i] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}
constexpr void put_u64_be(std::span<std::uint8_t, 8> out, std::uint64_t v) noexcept {
  for (std::size_t i = 0; i < 8; ++i) out[i] = static_cast<std::uint8_t>(v >> (56 - 8 * i));
}
[[nodiscard]] constexpr std::uint16_t get_u16_be(std::span<const std::uint8_t, 2> in) noexcept {
  return static_cast<std::uint16_t>((in[0] << 8) | in[1]);
}
[[nodiscard]] constexpr std::uint32_t get_u32_be(std::span<const std::uint8_t, 4> in) noexcept {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | in[i];
  return v;
}
[[nodiscard]] constexpr std::uint64_t get_u64_be(std::span<const std::uint8_t, 8> in) noexcept {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < 8; ++i) v = (v << 8) | in[i];
  return v;
}
/// IEEE 754 binary32/binary64 sent as their bit patterns (bit_cast), big-endian.
constexpr void put_f32_be(std::span<std::uint8_t, 4> out, float v) noexcept {
  put_u32_be(out, std::bit_cast<std::uint32_t>(v));
}
constexpr void put_f64_be(std::span<std::uint8_t, 8> out, double v) noexcept {
  put_u64_be(out, std::bit_cast<std::uint64_t>(v));
}
[[nodiscard]] constexpr float get_f32_be(std::span<const std::uint8_t, 4> in) noexcept {
  return std::bit_cast<float>(get_u32_be(in));
}
[[nodiscard]] constexpr double get_f64_be(std::span<const std::uint8_t, 8> in) noexcept {
  return std::bit_cast<double>(get_u64_be(in));
}

/// Sequential writer over a caller buffer. A write that does not fit writes nothing and makes
/// status() buffer_too_small for good (sticky), so a payload is laid out and checked once:
///   BeWriter w(buf); w.u16(apid); w.f64(mass_kg); if (w.status() != Status::ok) ...
class BeWriter {
 public:
  constexpr explicit BeWriter(std::span<std::uint8_t> out) noexcept : m_out(out) {}
  constexpr void u8(std::uint8_t v) noexcept {
    if (auto s = take(1); !s.empty()) s[0] = v;
  }
  constexpr void u16(std::uint16_t v) noexcept {
    if (auto s = take(2); !s.empty()) put_u16_be(s.first<2>(), v);
  }
  constexpr void u32(std::uint32_t v) noexcept {
    if (auto s = take(4); !s.empty()) put_u32_be(s.first<4>(), v);
  }
  constexpr void u64(std::uint64_t v) noexcept {
    if (auto s = take(8); !s.empty()) put_u64_be(s.first<8>(), v);
  }
  constexpr void f32(float v) noexcept { u32(std::bit_cast<std::uint32_t>(v)); }
  constexpr void f64(double v) noexcept { u64(std::bit_cast<std::uint64_t>(v)); }
  /// Octets written so far.
  [[nodiscard]] constexpr std::size_t size() const noexcept { return m_pos; }
  [[nodiscard]] constexpr std::span<const std::uint8_t> written() const noexcept {
    return std::span<const std::uint8_t>(m_out.data(), m_pos);
  }
  [[nodiscard]] constexpr Status status() const noexcept { return m_status; }

 private:
  constexpr std::span<std::uint8_t> take(std::size_t n) noexcept {
    if (m_status != Status::ok || m_out.size() - m_pos < n) {
      m_status = Status::buffer_too_small;
      return {};
    }
    auto s = m_out.subspan(m_pos, n);
    m_pos += n;
    return s;
  }
  std::span<std::uint8_t> m_out;
  std::size_t m_pos = 0;
  Status m_status = Status::ok;
};

/// Sequential reader over a received payload. A read past the end returns 0 and makes
/// status() malformed for good (sticky); check it once after reading all fields.
class BeReader {
 public:
  constexpr explicit BeReader(std::span<const std::uint8_t> in) noexcept : m_in(in) {}
  [[nodiscard]] constexpr std::uint8_t u8() noexcept {
    auto s = take(1);
    return s.empty() ? std::uint8_t{0} : s[0];
  }
  [[nodiscard]] constexpr std::uint16_t u16() noexcept {
    auto s = take(2);
    return s.empty() ? std::uint16_t{0} : get_u16_be(s.first<2>());
  }
  [[nodiscard]] constexpr std::uint32_t u32() noexcept {
    auto s = take(4);
    return s.empty() ? 0U : get_u32_be(s.first<4>());
  }
  [[nodiscard]] constexpr std::uint64_t u64() noexcept {
    auto s = take(8);
    return s.empty() ? 0U : get_u64_be(s.first<8>());
  }
  [[nodiscard]] constexpr float f32() noexcept { return std::bit_cast<float>(u32()); }
  [[nodiscard]] constexpr double f64() noexcept { return std::bit_cast<double>(u64()); }
  [[nodiscard]] constexpr std::size_t remaining() const noexcept { return m_in.size() - m_pos; }
  [[nodiscard]] constexpr Status status() const noexcept { return m_status; }

 private:
  constexpr std::span<const std::uint8_t> take(std::size_t n) noexcept {
    if (m_status != Status::ok || m_in.size() - m_pos < n) {
      m_status = Status::malformed;
      return {};
    }
    auto s = m_in.subspan(m_pos, n);
    m_pos += n;
    return s;
  }
  std::span<const std::uint8_t> m_in;
  std::size_t m_pos = 0;
  Status m_status = Status::ok;
};

}  // namespace dosekit::flight
