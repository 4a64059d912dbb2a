// COBS encoder and decoder (see cobs.hpp).
#include "dosekit/flight/cobs.hpp"

namespace dosekit::flight::cobs {

Result<std::size_t> encode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) noexcept {
  if (out.size() < max_encoded_size(in.size())) return std::unexpected(Status::buffer_too_small);
  // Each block: a code byte c (1..255) and c - 1 non-zero bytes; c < 255 means a 0x00 followed
  // in the input (except after the last block).
  std::size_t code_at = 0;
  std::size_t o = 1;
  std::uint8_t code = 1;
  for (const std::uint8_t b : in) {
    if (b == 0) {
      out[code_at] = code;
      code_at = o++;
      code = 1;
      continue;
    }
    out[o++] = b;
    if (++code == 0xFF) {
      out[code_at] = code;
      code_at = o++;
      code = 1;
    }
  }
  out[code_at] = code;
  return o;
}

Result<std::size_t> encode_frame(std::span<const std::uint8_t> packet,
                                 std::span<std::uint8_t> out) noexcept {
  if (out.size() < max_frame_size(packet.size())) return std::unexpected(Status::buffer_too_small);
  out[0] = kDelimiter;
  const auto n = encode(packet, out.subspan(1, out.size() - 2));
  if (!n) return n;
  out[1 + *n] = kDelimiter;
  return *n + 2;
}

Result<std::size_t> decode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) noexcept {
  if (in.empty()) return std::unexpected(Status::malformed);
  std::size_t i = 0;
  std::size_t o = 0;
  while (i < in.size()) {
    const std::uint8_t code = in[i++];
    if (code == 0) return std::unexpected(Status::malformed);
    for (std::uint8_t k = 1; k < code; ++k) {
      if (i >= in.size() || in[i] == 0) return std::unexpected(Status::malformed);
      if (o >= out.size()) return std::unexpected(Status::buffer_too_small);
      out[o++] = in[i++];
    }
    if (code != 0xFF && i < in.size()) {
      if (o >= out.size()) return std::unexpected(Status::buffer_too_small);
      out[o++] = 0;
    }
  }
  return o;
}

}  // namespace dosekit::flight::cobs
