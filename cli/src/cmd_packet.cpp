// `dosekit packet decode HEX` / `dosekit packet encode --apid N --type tm|tc [--seq N]
// [--seq-flags N] [--sec-hdr] --data HEX`: an operator tool over flightlib's CCSDS Space Packet
// codec (space_packet.hpp). Exit codes for decode: 0 for a packet the HIL link accepts; 2 for
// a CRC mismatch or header flags the link does not allow (the fields are still printed, as
// they are worth reading, and one line on stderr names the fault), and 2 with only that line
// for a structurally malformed packet. encode builds any CCSDS header (--seq-flags, --sec-hdr)
// so that packets the link refuses can be made on purpose.
#include <cctype>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "dosekit/cli/command.hpp"
#include "dosekit/flight/space_packet.hpp"

namespace dosekit::cli {
namespace {

namespace fl = dosekit::flight;

std::vector<std::uint8_t> parse_hex(std::string text, const std::string& what) {
  if (text.size() >= 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X'))
    text = text.substr(2);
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
  if (digits.size() % 2 != 0)
    throw UsageError(what + ": odd number of hex digits (" + std::to_string(digits.size()) + ")");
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
    if (used != text.size() - 2)
      throw UsageError(what + ": expected an integer, got '" + text + "'");
  } else {
    v = parse_int(text, what);
  }
  if (v < 0 || v > max)
    throw UsageError(what + " must be in 0.." + std::to_string(max) + ", got " + text);
  return v;
}

/// An unsigned integer in 0..max, decimal or 0x hex, as parse_uint reads it.
CLI::Validator uint_at_most(std::int64_t max) {
  return {[max](std::string& text) {
            try {
              (void)parse_uint(text, "", max);
              return std::string();
            } catch (const UsageError& e) {
              const std::string m = e.what();
              return m.rfind(": ", 0) == 0 ? m.substr(2) : m.substr(1);  // drop the empty name
            }
          },
          "0.." + std::to_string(max)};
}

struct DecodeCmd {
  std::string hex;
  bool json = false;
};

int run_packet_decode(const DecodeCmd& o) {
  const bool json = o.json;
  if (o.hex.empty()) throw UsageError("expected one packet as hex (dosekit packet decode HEX)");
  const auto bytes = parse_hex(o.hex, "HEX");
  const auto d = fl::decode_space_packet(bytes, {}, fl::kAnyHeader);
  if (!d && d.error() != fl::Status::bad_crc) {
    // Name the structural fault precisely.
    if (bytes.size() < fl::kPrimaryHeaderSize + fl::kCrcSize) {
      throw UsageError("malformed packet: " + std::to_string(bytes.size()) +
                       " octets, shorter than header + CRC (" +
                       std::to_string(fl::kPrimaryHeaderSize + fl::kCrcSize) + ")");
    }
    const auto h = fl::parse_primary_header(
        std::span<const std::uint8_t>(bytes).first<fl::kPrimaryHeaderSize>());
    if (h.version != 0)
      throw UsageError("malformed packet: version " + std::to_string(h.version) + " (must be 0)");
    throw UsageError(
        "malformed packet: length field " + std::to_string(h.data_length) + " means " +
        std::to_string(static_cast<std::size_t>(h.data_length) + 1 + fl::kPrimaryHeaderSize) +
        " octets with the header, got " + std::to_string(bytes.size()));
  }
  const std::span<const std::uint8_t> in(bytes);
  const auto h = fl::parse_primary_header(in.first<fl::kPrimaryHeaderSize>());
  const std::size_t body = bytes.size() - fl::kCrcSize;
  const std::uint16_t crc_rx = fl::get_u16_be(in.subspan(body).first<2>());
  const std::uint16_t crc_calc = fl::crc16_ccitt(in.first(body), 0xFFFF);
  Json r = Json::object();
  r["version"] = h.version;
  r["type"] = h.type == fl::PacketType::tc ? "tc" : "tm";
  r["sec_hdr"] = h.sec_hdr;
  r["apid"] = h.apid;
  r["seq_flags"] = h.seq_flags;
  r["seq_count"] = h.seq_count;
  r["data_length"] = h.data_length;
  r["crc_ok"] = crc_rx == crc_calc;
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04x", crc_rx);
  r["crc"] = buf;
  std::snprintf(buf, sizeof buf, "%04x", crc_calc);
  r["crc_computed"] = buf;
  r["payload_hex"] = to_hex(in.subspan(fl::kPrimaryHeaderSize, body - fl::kPrimaryHeaderSize));
  emit(r, json);
  std::string fault;
  if (crc_rx != crc_calc) {
    fault = "CRC mismatch: received " + r["crc"].get<std::string>() + ", computed " +
            r["crc_computed"].get<std::string>();
  } else if (!fl::header_allowed(h, fl::kHilLinkRules)) {
    fault = h.seq_flags != 3 ? "sequence flags " + std::to_string(h.seq_flags) +
                                   " (the HIL link allows 3 only: unsegmented)"
                             : std::string("secondary header flag set (the HIL link has none)");
  }
  if (fault.empty()) return 0;
  std::fprintf(stderr, "dosekit packet decode: malformed packet: %s\n", fault.c_str());
  return 2;
}

struct EncodeCmd {
  std::string apid, type, seq = "0", seq_flags = "3", data;
  bool sec_hdr = false;
  bool json = false;
};

int run_packet_encode(const EncodeCmd& o) {
  const bool json = o.json;
  fl::SpacePacketHeader h;
  h.apid = static_cast<std::uint16_t>(parse_uint(o.apid, "--apid", fl::kMaxApid));
  h.type = o.type == "tc" ? fl::PacketType::tc : fl::PacketType::tm;
  h.seq_count = static_cast<std::uint16_t>(parse_uint(o.seq, "--seq", fl::kMaxSeqCount));
  h.seq_flags = static_cast<std::uint8_t>(parse_uint(o.seq_flags, "--seq-flags", 3));
  h.sec_hdr = o.sec_hdr;
  const auto payload = parse_hex(o.data, "--data");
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
    r["hex"] = hex;
    r["length"] = out.size();
    emit(r, true);
  } else {
    std::printf("%s\n", hex.c_str());
  }
  return 0;
}

RunFn setup_packet(CLI::App& app) {
  app.footer(
      "dosekit packet decode HEX [--json]\n"
      "dosekit packet encode --apid N --type tm|tc [--seq N] --data HEX [--json]\n"
      "  CCSDS Space Packet tool (see `dosekit packet decode --help`).  docs/estimator.md");
  return {};
}

RunFn setup_packet_decode(CLI::App& app) {
  auto o = std::make_shared<DecodeCmd>();
  app.add_option("HEX", o->hex, "the packet as hex digits (0x prefix and ' ', ':', '_' allowed)");
  add_json_flag(app, o->json);
  app.footer(
      "CCSDS Space Packet header fields and CRC check of a packet given as hex; a CRC\n"
      "mismatch or flags the HIL link refuses print the fields and exit 2, a malformed\n"
      "packet exits 2.  docs/estimator.md");
  return [o] { return run_packet_decode(*o); };
}

RunFn setup_packet_encode(CLI::App& app) {
  auto o = std::make_shared<EncodeCmd>();
  app.add_option("--apid", o->apid, "application process id, decimal or 0x hex")
      ->required()
      ->check(uint_at_most(fl::kMaxApid));
  app.add_option("--type", o->type, "packet type: telemetry or telecommand")
      ->required()
      ->check(CLI::IsMember({"tm", "tc"}));
  app.add_option("--seq", o->seq, "sequence count")
      ->check(uint_at_most(fl::kMaxSeqCount))
      ->capture_default_str();
  app.add_option("--seq-flags", o->seq_flags, "sequence flags (3: unsegmented)")
      ->check(uint_at_most(3))
      ->capture_default_str();
  app.add_flag("--sec-hdr", o->sec_hdr, "set the secondary header flag");
  app.add_option("--data", o->data, "payload as hex digits")->required();
  add_json_flag(app, o->json);
  app.footer("A Space Packet with CRC-16 trailer, as hex.  docs/estimator.md");
  return [o] { return run_packet_encode(*o); };
}

}  // namespace

DOSEKIT_COMMAND("packet", "CCSDS Space Packet tool: packet decode HEX | packet encode ...",
                setup_packet);
DOSEKIT_COMMAND("packet decode",
                "decode a CCSDS Space Packet given as hex (header fields, CRC check)",
                setup_packet_decode);
DOSEKIT_COMMAND("packet encode",
                "encode a CCSDS Space Packet (CRC-16-CCITT trailer) and print it as hex",
                setup_packet_encode);

}  // namespace dosekit::cli
