// CCSDS Space Packet codec: golden bytes, round trips, every named rejection, bounds, helpers.
#include "dosekit/flight/space_packet.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace dosekit::flight;

std::vector<std::uint8_t> from_hex(const char* hex) {
  std::vector<std::uint8_t> v;
  auto nib = [](char c) { return c <= '9' ? c - '0' : c - 'a' + 10; };
  for (; hex[0] != 0 && hex[1] != 0; hex += 2) {
    v.push_back(static_cast<std::uint8_t>(nib(hex[0]) * 16 + nib(hex[1])));
  }
  return v;
}

// Computed independently (Python, bit-by-bit CRC; the snippet is in docs/estimator.md):
// TM, APID 0x123, unsegmented, seq 5, payload 01 02 03.
const char* const kGoldenHex = "0123c0050004010203de98";

TEST(SpacePacket, EncodesTheHandComputedGoldenPacket) {
  SpacePacketHeader h;
  h.apid = 0x123;
  h.seq_count = 5;
  const std::array<std::uint8_t, 3> payload{1, 2, 3};
  std::array<std::uint8_t, 32> out{};
  auto n = encode_space_packet(h, payload, out);
  ASSERT_TRUE(n.has_value());
  EXPECT_EQ(*n, 11U);
  EXPECT_EQ(std::vector<std::uint8_t>(out.begin(), out.begin() + 11), from_hex(kGoldenHex));
}

TEST(SpacePacket, DecodesTheGoldenPacketFieldByField) {
  auto in = from_hex(kGoldenHex);
  auto d = decode_space_packet(in);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->header.version, 0);
  EXPECT_EQ(d->header.type, PacketType::tm);
  EXPECT_FALSE(d->header.sec_hdr);
  EXPECT_EQ(d->header.apid, 0x123);
  EXPECT_EQ(d->header.seq_flags, 3);
  EXPECT_EQ(d->header.seq_count, 5);
  EXPECT_EQ(d->header.data_length, 4);  // 3 payload + 2 CRC - 1
  ASSERT_EQ(d->payload.size(), 3U);
  EXPECT_EQ(d->payload[0], 1);
  EXPECT_EQ(d->payload[2], 3);
  EXPECT_EQ(d->payload.data(), in.data() + kPrimaryHeaderSize);  // a view, no copy
}

TEST(SpacePacket, HeaderBitFieldsLandInTheirCcsdsPositions) {
  SpacePacketHeader h;
  h.type = PacketType::tc;
  h.sec_hdr = true;
  h.apid = kMaxApid;
  h.seq_flags = 1;
  h.seq_count = kMaxSeqCount;
  std::array<std::uint8_t, 8> out{};
  ASSERT_TRUE(encode_space_packet(h, {}, out).has_value());
  // 000 1 1 11111111111 -> 0x1FFF ; 01 11111111111111 -> 0x7FFF ; length 0x0001
  EXPECT_EQ(out[0], 0x1F);
  EXPECT_EQ(out[1], 0xFF);
  EXPECT_EQ(out[2], 0x7F);
  EXPECT_EQ(out[3], 0xFF);
  EXPECT_EQ(out[4], 0x00);
  EXPECT_EQ(out[5], 0x01);
  EXPECT_EQ(decode_space_packet(out).error(), Status::malformed);  // not on the HIL link
  auto d = decode_space_packet(out, {}, kAnyHeader);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->header.type, PacketType::tc);
  EXPECT_TRUE(d->header.sec_hdr);
  EXPECT_EQ(d->header.apid, kMaxApid);
  EXPECT_EQ(d->header.seq_flags, 1);
  EXPECT_EQ(d->header.seq_count, kMaxSeqCount);
  EXPECT_TRUE(d->payload.empty());
}

TEST(SpacePacket, RandomHeadersAndPayloadsRoundTrip) {
  std::mt19937 rng(7);
  std::vector<std::uint8_t> payload, out;
  for (int trial = 0; trial < 300; ++trial) {
    SpacePacketHeader h;
    h.type = (rng() & 1U) != 0 ? PacketType::tc : PacketType::tm;
    h.sec_hdr = (rng() & 1U) != 0;
    h.apid = static_cast<std::uint16_t>(rng() % (kMaxApid + 1U));
    h.seq_flags = static_cast<std::uint8_t>(rng() % 4U);
    h.seq_count = static_cast<std::uint16_t>(rng() % (kMaxSeqCount + 1U));
    payload.resize(rng() % 200U);
    for (auto& b : payload) b = static_cast<std::uint8_t>(rng());
    out.assign(payload.size() + kPrimaryHeaderSize + kCrcSize, 0);
    auto n = encode_space_packet(h, payload, out);
    ASSERT_TRUE(n.has_value());
    ASSERT_EQ(*n, out.size());
    auto d = decode_space_packet(out, {}, kAnyHeader);
    ASSERT_TRUE(d.has_value()) << to_string(d.error());
    EXPECT_EQ(decode_space_packet(out).has_value(), h.seq_flags == 3 && !h.sec_hdr);
    EXPECT_EQ(d->header.type, h.type);
    EXPECT_EQ(d->header.sec_hdr, h.sec_hdr);
    EXPECT_EQ(d->header.apid, h.apid);
    EXPECT_EQ(d->header.seq_flags, h.seq_flags);
    EXPECT_EQ(d->header.seq_count, h.seq_count);
    EXPECT_EQ(std::vector<std::uint8_t>(d->payload.begin(), d->payload.end()), payload);
  }
}

TEST(SpacePacket, TheHilLinkRefusesSegmentsAndSecondaryHeadersEvenWithAGoodCrc) {
  // Each sequence-flag value and the secondary-header flag, CRC correct: only flags 3 with no
  // secondary header pass kHilLinkRules; a corrupted CRC is still reported as bad_crc first.
  std::array<std::uint8_t, 16> out{};
  const std::array<std::uint8_t, 2> p{7, 7};
  for (std::uint8_t flags = 0; flags < 4; ++flags) {
    for (const bool sec : {false, true}) {
      SpacePacketHeader h;
      h.apid = 0x100;
      h.seq_flags = flags;
      h.sec_hdr = sec;
      const auto n = encode_space_packet(h, p, out);
      ASSERT_TRUE(n.has_value());
      const std::span<const std::uint8_t> pkt(out.data(), *n);
      const bool allowed = flags == 3 && !sec;
      const auto d = decode_space_packet(pkt);
      EXPECT_EQ(d.has_value(), allowed) << int(flags) << sec;
      if (!allowed) {
        EXPECT_EQ(d.error(), Status::malformed);
      }
      EXPECT_TRUE(decode_space_packet(pkt, {}, kAnyHeader).has_value());
      EXPECT_EQ(decode_space_packet(pkt, {}, LinkRules{true, false}).has_value(), !sec);
      EXPECT_EQ(decode_space_packet(pkt, {}, LinkRules{false, true}).has_value(), flags == 3);
      out[*n - 1] ^= 1U;
      EXPECT_EQ(decode_space_packet(pkt).error(), Status::bad_crc);
    }
  }
}

TEST(SpacePacket, EncodeRejectsOutOfRangeFieldsAndSmallBuffers) {
  std::array<std::uint8_t, 64> out{};
  const std::array<std::uint8_t, 4> p{9, 9, 9, 9};
  SpacePacketHeader h;
  h.apid = kMaxApid + 1;
  EXPECT_EQ(encode_space_packet(h, p, out).error(), Status::invalid_parameter);
  h = {};
  h.version = 1;
  EXPECT_EQ(encode_space_packet(h, p, out).error(), Status::invalid_parameter);
  h = {};
  h.seq_flags = 4;
  EXPECT_EQ(encode_space_packet(h, p, out).error(), Status::invalid_parameter);
  h = {};
  h.seq_count = kMaxSeqCount + 1;
  EXPECT_EQ(encode_space_packet(h, p, out).error(), Status::invalid_parameter);
  h = {};
  // 4 + 6 + 2 = 12 octets needed: 11 is one short, 12 fits exactly.
  EXPECT_EQ(encode_space_packet(h, p, std::span(out).first(11)).error(), Status::buffer_too_small);
  EXPECT_EQ(encode_space_packet(h, p, std::span(out).first(12)).value(), 12U);
}

TEST(SpacePacket, EncodeNeverWritesPastTheReportedLength) {
  std::array<std::uint8_t, 32> out;
  out.fill(0xAA);
  const std::array<std::uint8_t, 2> p{1, 2};
  auto n = encode_space_packet(SpacePacketHeader{}, p, out);
  ASSERT_TRUE(n.has_value());
  for (std::size_t i = *n; i < out.size(); ++i) EXPECT_EQ(out[i], 0xAA) << i;
}

TEST(SpacePacket, DecodeRejectsShortBuffersAsMalformed) {
  auto in = from_hex(kGoldenHex);
  for (std::size_t len = 0; len < kPrimaryHeaderSize + kCrcSize; ++len) {
    EXPECT_EQ(decode_space_packet(std::span(in).first(len)).error(), Status::malformed) << len;
  }
}

TEST(SpacePacket, DecodeRejectsALengthFieldThatDisagreesWithTheBuffer) {
  auto in = from_hex(kGoldenHex);
  // Truncated by one octet and extended by one octet: both disagree with data_length = 4.
  EXPECT_EQ(decode_space_packet(std::span(in).first(in.size() - 1)).error(), Status::malformed);
  auto longer = in;
  longer.push_back(0);
  EXPECT_EQ(decode_space_packet(longer).error(), Status::malformed);
  // data_length = 0 means a one-octet data field: no room for the CRC.
  auto zero_len = from_hex("0123c0050000ab");
  zero_len.push_back(0);  // 8 octets, but the field says 7
  EXPECT_EQ(decode_space_packet(zero_len).error(), Status::malformed);
}

TEST(SpacePacket, DecodeRejectsANonZeroVersionAsMalformed) {
  auto in = from_hex(kGoldenHex);
  in[0] = static_cast<std::uint8_t>(in[0] | 0x20);  // version 1
  EXPECT_EQ(decode_space_packet(in).error(), Status::malformed);
}

TEST(SpacePacket, DecodeRejectsEverySingleBitFlipInTheBody) {
  const auto good = from_hex(kGoldenHex);
  for (std::size_t i = 0; i < good.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      auto in = good;
      in[i] = static_cast<std::uint8_t>(in[i] ^ (1U << bit));
      auto d = decode_space_packet(in);
      ASSERT_FALSE(d.has_value()) << "byte " << i << " bit " << bit;
      // Flips in the version bits or length field are structural; the rest are CRC faults.
      const bool structural = (i == 0 && bit >= 5) || i == 4 || i == 5;
      EXPECT_EQ(d.error(), structural ? Status::malformed : Status::bad_crc)
          << "byte " << i << " bit " << bit;
    }
  }
}

TEST(SpacePacket, DecodeFiltersApidsOnlyWhenAListIsGiven) {
  auto in = from_hex(kGoldenHex);
  const std::array<std::uint16_t, 2> other{0x100, 0x200};
  const std::array<std::uint16_t, 2> mine{0x100, 0x123};
  EXPECT_EQ(decode_space_packet(in, other).error(), Status::unknown_apid);
  EXPECT_TRUE(decode_space_packet(in, mine).has_value());
  EXPECT_TRUE(decode_space_packet(in, {}).has_value());
  // A corrupted packet reports its CRC, not an APID verdict made from corrupted bits.
  in[1] = 0x24;
  EXPECT_EQ(decode_space_packet(in, other).error(), Status::bad_crc);
}

TEST(SpacePacket, BigEndianHelpersRoundTripAndUseNetworkOrder) {
  std::array<std::uint8_t, 8> b{};
  put_u32_be(std::span(b).first<4>(), 0x01020304U);
  EXPECT_EQ(b[0], 1);
  EXPECT_EQ(b[3], 4);
  put_u64_be(b, 0x0102030405060708ULL);
  EXPECT_EQ(b[7], 8);
  EXPECT_EQ(get_u64_be(b), 0x0102030405060708ULL);
  put_f64_be(b, -1.5);
  EXPECT_EQ(b[0], 0xBF);  // sign + exponent of -1.5 = 0xBFF8000000000000
  EXPECT_EQ(b[1], 0xF8);
  EXPECT_EQ(get_f64_be(b), -1.5);
  put_f32_be(std::span(b).first<4>(), 0.1f);
  EXPECT_EQ(get_f32_be(std::span<const std::uint8_t>(b).first<4>()), 0.1f);
  put_u16_be(std::span(b).first<2>(), 0xBEEF);
  EXPECT_EQ(get_u16_be(std::span<const std::uint8_t>(b).first<2>()), 0xBEEF);
}

TEST(SpacePacket, WriterAndReaderStopAtTheBufferEndWithAStickyStatus) {
  std::array<std::uint8_t, 11> buf{};
  BeWriter w(buf);
  w.u16(7);
  w.f64(3.25);
  EXPECT_EQ(w.status(), Status::ok);
  EXPECT_EQ(w.size(), 10U);
  w.u16(1);  // needs 2, 1 left: nothing written
  EXPECT_EQ(w.status(), Status::buffer_too_small);
  EXPECT_EQ(w.size(), 10U);
  w.u8(1);  // would fit, but the writer has already failed
  EXPECT_EQ(w.size(), 10U);

  BeReader r(std::span<const std::uint8_t>(buf).first(10));
  EXPECT_EQ(r.u16(), 7);
  EXPECT_EQ(r.f64(), 3.25);
  EXPECT_EQ(r.status(), Status::ok);
  EXPECT_EQ(r.remaining(), 0U);
  EXPECT_EQ(r.u32(), 0U);
  EXPECT_EQ(r.status(), Status::malformed);
}

// Corpus replay: every file of tests/data/packet_corpus/ (seeds from fuzz/make_seed_corpus.py
// plus anything the fuzzer found) goes through the decoder from an exactly-sized heap buffer,
// so an out-of-bounds read is an ASan error under the asan preset. Seeds named valid_* must
// decode, bad_crc* must be a CRC fault, the other seeds must be rejected; any packet that
// decodes must re-encode to the same bytes (so the decoder cannot accept garbage silently).
// The seeds are judged as any CCSDS packet (kAnyHeader); the HIL link's verdict must be that
// one plus its flag rules.
TEST(SpacePacket, CorpusReplayNeverCrashesAndGivesTheExpectedVerdicts) {
  const std::filesystem::path dir =
      std::filesystem::path(DOSEKIT_SOURCE_DIR) / "tests/data/packet_corpus";
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    ++files;
    const std::string name = entry.path().filename().string();
    std::ifstream f(entry.path(), std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)),
                                          std::istreambuf_iterator<char>());
    // Exactly-sized copy on the heap: ASan redzones sit right after the last octet.
    auto heap = std::make_unique<std::uint8_t[]>(bytes.size());  // new T[0] is valid, too
    std::copy(bytes.begin(), bytes.end(), heap.get());
    const std::span<const std::uint8_t> in(heap.get(), bytes.size());
    const std::array<std::uint16_t, 1> only{0x123};
    const auto any = decode_space_packet(in, {}, kAnyHeader);  // the seeds are any CCSDS
    const auto filtered = decode_space_packet(in, only, kAnyHeader);
    const auto link = decode_space_packet(in);
    EXPECT_EQ(link.has_value(), any.has_value() && header_allowed(any->header, kHilLinkRules))
        << name;
    if (any.has_value()) {
      std::vector<std::uint8_t> again(in.size() + 4, 0);
      auto n = encode_space_packet(any->header, any->payload, again);
      ASSERT_TRUE(n.has_value()) << name;
      again.resize(*n);
      EXPECT_EQ(again, bytes) << name << ": decoded but does not re-encode to itself";
      EXPECT_EQ(filtered.has_value(), any->header.apid == 0x123) << name;
    } else {
      EXPECT_FALSE(filtered.has_value()) << name;
    }
    if (name.starts_with("valid_")) {
      EXPECT_TRUE(any.has_value()) << name;
    } else if (name.starts_with("bad_crc")) {
      ASSERT_FALSE(any.has_value()) << name;
      EXPECT_EQ(any.error(), Status::bad_crc) << name;
    } else if (!name.starts_with("crash-") && !name.starts_with("found_")) {
      ASSERT_FALSE(any.has_value()) << name;
      EXPECT_EQ(any.error(), Status::malformed) << name;
    }
  }
  EXPECT_GE(files, 13);  // the seeds of fuzz/make_seed_corpus.py
}

}  // namespace
