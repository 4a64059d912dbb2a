// `dosekit packet decode HEX` / `dosekit packet encode --apid N --type tm|tc [--seq N]
// [--seq-flags N] [--sec-hdr] --data HEX`: an operator tool over flightlib's CCSDS Space Packet
// codec (space_packet.hpp). Exit codes for decode: 0 with crc_ok=false for a CRC mismatch (the
// header is still worth reading), 2 naming the fault for a structurally malformed packet.
#include <cctype>
#include <cstdio>
#include <string>
#include <vector>

#include "dosekit/cli/command.hpp"
#include "dosekit/flight/space_packet.hpp"

namespace dosekit::cli {
namespace {

namespace fl = dosekit::flight;

std::vector<std::uint8_t> parse_hex(std::string text, const std::string& what) {
  if (text.size() >= 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) text = text.substr(2);
  std::string digits;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == ' ' || c == ':' || c == '_') continue;  // allowed separators
    if (!std::isxdigit(static_cast<unsigned char>(c))) {
      throw UsageError(what + ": '" + std::string(1, c) + "' at position " + std::to_string(i + 1) +
                       " is not a hex digit");
    }
    digits += c;
  }
  if (digits.size() % 2 != 0) throw UsageError(what + ": odd number of hex digits (" + std::to_string(digits.size()) + ")");
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i < digits.size(); i += 2) {
    out.push_back(static_cast<std::uint8_t>(std::stoul(digits.substr(i, 2), nullptr, 16)));
  }
  return out;
}

std::string to_hex(std::span<const std::uint8_t> b) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (auto v : b) {
    s += d[v >> 4];
    s += d[v & 15];
  }
  return s;
}

std::int64_t parse_uint(const std::string& text, const std::string& what, std::int64_t max) {
  std::int64_t v = 0;
  if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
    std::size_t used = 0;
    try {
      v = static_cast<std::int64_t>(std::stoull(text.substr(2), &used, 16));
    } catch (...) {
      used = 0;
    }
    if (used != text.size() - 2) throw UsageError(what + ": expected an integer, got '" + text + "'");
  } else {
    v = parse_int(text, what);
  }
  if (v < 0 || v > max) throw UsageError(what + " must be in 0.." + std::to_string(max) + ", got " + text);
  return v;
}

int run_packet_decode(const std::vector<std::string>& args) {
  Args a(args, {"json"});
  const bool json = a.flag("json");
  a.finish();
  if (a.positional().size() != 1) throw UsageError("expected one packet as hex (dosekit packet decode HEX)");
  const auto bytes = parse_hex(a.positional()[0], "HEX");
  const auto d = fl::decode_space_packet(bytes);
  if (!d && d.error() != fl::Status::bad_crc) {
    // Name the structural fault precisely.
    if (bytes.size() < fl::kPrimaryHeaderSize + fl::kCrcSize) {
      throw UsageError("malformed packet: " + std::to_string(bytes.size()) + " octets, shorter than header + CRC (" +
                       std::to_string(fl::kPrimaryHeaderSize + fl::kCrcSize) + ")");
    }
    const auto h = fl::parse_primary_header(std::span<const std::uint8_t>(bytes).first<fl::kPrimaryHeaderSize>());
    if (h.version != 0) throw UsageError("malformed packet: version " + std::to_string(h.version) + " (must be 0)");
    throw UsageError("malformed packet: length field " + std::to_string(h.data_length) + " means " +
                     std::to_string(static_cast<std::size_t>(h.data_length) + 1 + fl::kPrimaryHeaderSize) +
                     " octets with the header, got " + std::to_string(bytes.size()));
  }
  const std::span<const std::uint8_t> in(bytes);
  const auto h = fl::parse_primary_header(in.first<fl::kPrimaryHeaderSize>());
  const std::size_t body = bytes.size() - fl::kCrcSize;
  const std::uint16_t crc_rx = fl::get_u16_be(in.subspan(body).first<2>());
  const std::uint16_t crc_calc = fl::crc16_ccitt(in.first(body), 0xFFFF);
  Json r = Json::object();
  r.set("version", h.version);
  r.set("type", h.type == fl::PacketType::tc ? "tc" : "tm");
  r.set("sec_hdr", h.sec_hdr);
  r.set("apid", h.apid);
  r.set("seq_flags", h.seq_flags);
  r.set("seq_count", h.seq_count);
  r.set("data_length", h.data_length);
  r.set("crc_ok", crc_rx == crc_calc);
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04x", crc_rx);
  r.set("crc", buf);
  std::snprintf(buf, sizeof buf, "%04x", crc_calc);
  r.set("crc_computed", buf);
  r.set("payload_hex", to_hex(in.subspan(fl::kPrimaryHeaderSize, body - fl::kPrimaryHeaderSize)));
  emit(r, json);
  return 0;
}

int run_packet_encode(const std::vector<std::string>& args) {
  Args a(args, {"json", "sec-hdr"});
  const bool json = a.flag("json");
  fl::SpacePacketHeader h;
  h.apid = static_cast<std::uint16_t>(parse_uint(a.req_string("apid"), "--apid", fl::kMaxApid));
  h.type = a.get_choice("type", "", {"tm", "tc"}) == "tc" ? fl::PacketType::tc : fl::PacketType::tm;
  if (!a.has("type")) throw UsageError("missing required option --type (tm or tc)");
  h.seq_count = static_cast<std::uint16_t>(parse_uint(a.get_string("seq", "0"), "--seq", fl::kMaxSeqCount));
  h.seq_flags = static_cast<std::uint8_t>(parse_uint(a.get_string("seq-flags", "3"), "--seq-flags", 3));
  h.sec_hdr = a.flag("sec-hdr");
  const auto payload = parse_hex(a.req_string("data"), "--data");
  a.finish();
  if (payload.size() > fl::kMaxPayloadSize) {
    throw UsageError("--data: " + std::to_string(payload.size()) + " octets, at most " +
                     std::to_string(fl::kMaxPayloadSize) + " fit one packet");
  }
  std::vector<std::uint8_t> out(payload.size() + fl::kPrimaryHeaderSize + fl::kCrcSize);
  const auto n = fl::encode_space_packet(h, payload, out);
  if (!n) throw UsageError(std::string("encode failed: ") + fl::to_string(n.error()));
  out.resize(*n);
  const std::string hex = to_hex(out);
  if (json) {
    Json r = Json::object();
    r.set("hex", hex);
    r.set("length", out.size());
    emit(r, true);
  } else {
    std::printf("%s\n", hex.c_str());
  }
  return 0;
}

int run_packet(const std::vector<std::string>& args) {
  Args a(args, {"json"});
  (void)a.flag("json");
  a.finish();
  throw UsageError(a.positional().empty() ? "expected a subcommand: decode or encode"
                                          : "unknown subcommand '" + a.positional()[0] + "' (decode or encode)");
}

}  // namespace

DOSEKIT_COMMAND("packet", "CCSDS Space Packet tool: packet decode HEX | packet encode ...", run_packet);
DOSEKIT_COMMAND("packet decode", "decode a CCSDS Space Packet given as hex (header fields, CRC check)", run_packet_decode);
DOSEKIT_COMMAND("packet encode", "encode a CCSDS Space Packet (CRC-16-CCITT trailer) and print it as hex", run_packet_encode);

}  // namespace dosekit::cli
