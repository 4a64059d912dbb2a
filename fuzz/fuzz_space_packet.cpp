// libFuzzer target for the Space Packet decoder: any byte string must be rejected with a named
// error or decode into a packet that re-encodes to exactly the same bytes. Build:
// docs/estimator.md.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>

#include "dosekit/flight/space_packet.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dosekit::flight;
  const std::span<const std::uint8_t> in(data, size);
  const std::uint16_t apids[2] = {0x123, 0x7FF};
  const auto d = decode_space_packet(in, apids);
  const auto any = decode_space_packet(in, {}, kAnyHeader);
  const auto link = decode_space_packet(in);  // the HIL link's rules
  if (link.has_value() != (any.has_value() && header_allowed(any->header, kHilLinkRules))) {
    std::abort();  // the link rules disagree with the permissive verdict plus the flag check
  }
  if (d.has_value() !=
      (link.has_value() && (link->header.apid == 0x123 || link->header.apid == 0x7FF))) {
    std::abort();  // the APID filter disagrees with the unfiltered verdict
  }
  if (any.has_value()) {
    static std::uint8_t out[65536 + kPrimaryHeaderSize + kCrcSize];
    const auto n = encode_space_packet(any->header, any->payload, out);
    if (!n.has_value() || *n != size || std::memcmp(out, data, size) != 0) std::abort();
  } else if (any.error() != Status::malformed && any.error() != Status::bad_crc) {
    std::abort();  // only the two named structural verdicts exist without an APID list
  }
  return 0;
}
