// CCSDS Space Packet encode/decode with CRC-16-CCITT trailer (see space_packet.hpp).
#include "dosekit/flight/space_packet.hpp"

namespace dosekit::flight {

SpacePacketHeader parse_primary_header(
    std::span<const std::uint8_t, kPrimaryHeaderSize> in) noexcept {
  const std::uint16_t w0 = get_u16_be(in.subspan<0, 2>());
  const std::uint16_t w1 = get_u16_be(in.subspan<2, 2>());
  SpacePacketHeader h;
  h.version = static_cast<std::uint8_t>(w0 >> 13);
  h.type = ((w0 >> 12) & 1U) != 0 ? PacketType::tc : PacketType::tm;
  h.sec_hdr = ((w0 >> 11) & 1U) != 0;
  h.apid = static_cast<std::uint16_t>(w0 & kMaxApid);
  h.seq_flags = static_cast<std::uint8_t>(w1 >> 14);
  h.seq_count = static_cast<std::uint16_t>(w1 & kMaxSeqCount);
  h.data_length = get_u16_be(in.subspan<4, 2>());
  return h;
}

Result<std::size_t> encode_space_packet(const SpacePacketHeader& h,
                                        std::span<const std::uint8_t> payload,
                                        std::span<std::uint8_t> out) noexcept {
  if (h.version != 0 || h.apid > kMaxApid || h.seq_flags > 3 || h.seq_count > kMaxSeqCount ||
      (h.type != PacketType::tm && h.type != PacketType::tc) || payload.size() > kMaxPayloadSize) {
    return fail(Status::invalid_parameter);
  }
  const std::size_t total = kPrimaryHeaderSize + payload.size() + kCrcSize;
  if (out.size() < total) return fail(Status::buffer_too_small);

  const auto type_bit = static_cast<std::uint16_t>(h.type == PacketType::tc ? 1U : 0U);
  const auto w0 =
      static_cast<std::uint16_t>((type_bit << 12) | ((h.sec_hdr ? 1U : 0U) << 11) | h.apid);
  const auto w1 =
      static_cast<std::uint16_t>((static_cast<unsigned>(h.seq_flags) << 14) | h.seq_count);
  const auto data_length = static_cast<std::uint16_t>(payload.size() + kCrcSize - 1);
  put_u16_be(out.subspan<0, 2>(), w0);
  put_u16_be(out.subspan<2, 2>(), w1);
  put_u16_be(out.subspan<4, 2>(), data_length);
  for (std::size_t i = 0; i < payload.size(); ++i) out[kPrimaryHeaderSize + i] = payload[i];
  const std::size_t body = kPrimaryHeaderSize + payload.size();
  const std::uint16_t crc = crc16_ccitt(out.first(body), 0xFFFF);
  put_u16_be(out.subspan(body).first<2>(), crc);
  return total;
}

Result<DecodedPacket> decode_space_packet(std::span<const std::uint8_t> in,
                                          std::span<const std::uint16_t> accepted_apids,
                                          LinkRules rules) noexcept {
  if (in.size() < kPrimaryHeaderSize + kCrcSize) return fail(Status::malformed);
  const SpacePacketHeader h = parse_primary_header(in.first<kPrimaryHeaderSize>());
  if (h.version != 0) return fail(Status::malformed);
  // The length field must describe exactly this buffer (one packet per datagram) and leave
  // room for the CRC: data field = data_length + 1 octets >= kCrcSize.
  const std::size_t data_field = static_cast<std::size_t>(h.data_length) + 1;
  if (data_field < kCrcSize || in.size() - kPrimaryHeaderSize != data_field) {
    return fail(Status::malformed);
  }
  const std::size_t body = in.size() - kCrcSize;
  const std::uint16_t crc_rx = get_u16_be(in.subspan(body).first<2>());
  if (crc16_ccitt(in.first(body), 0xFFFF) != crc_rx) return fail(Status::bad_crc);
  if (!header_allowed(h, rules)) return fail(Status::malformed);
  if (!accepted_apids.empty()) {
    bool known = false;
    for (const std::uint16_t a : accepted_apids) known = known || a == h.apid;
    if (!known) return fail(Status::unknown_apid);
  }
  return DecodedPacket{h, in.subspan(kPrimaryHeaderSize, body - kPrimaryHeaderSize)};
}

}  // namespace dosekit::flight
