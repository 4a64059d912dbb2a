// COBS framing of packets on a byte stream (cobs.hpp): every packet survives the round trip,
// the encoding holds no delimiter, and a receiver resynchronises at the next delimiter after
// dropped, corrupted or over-long input.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "dosekit/flight/cobs.hpp"

namespace cobs = dosekit::flight::cobs;
using Bytes = std::vector<std::uint8_t>;

namespace {

Bytes frame(const Bytes& packet) {
  Bytes out(cobs::max_frame_size(packet.size()));
  const auto n = cobs::encode_frame(packet, out);
  EXPECT_TRUE(n.has_value());
  out.resize(*n);
  return out;
}

// Pushes the stream, returns the decoded packets and counts the malformed frames.
template <std::size_t N>
std::vector<Bytes> deframe(cobs::Deframer<N>& d, const Bytes& stream, int* malformed = nullptr) {
  std::vector<Bytes> out;
  for (const std::uint8_t b : stream) {
    const auto ev = d.push(b);
    if (ev == cobs::DeframeEvent::packet) out.emplace_back(d.packet().begin(), d.packet().end());
    if (ev == cobs::DeframeEvent::malformed && malformed != nullptr) ++*malformed;
  }
  return out;
}

}  // namespace

TEST(Cobs, EveryPacketRoundTripsAndTheEncodingHoldsNoDelimiter) {
  std::mt19937 rng(7);
  std::vector<Bytes> cases = {{},
                              {0},
                              {0, 0},
                              {1},
                              {0, 1, 0},
                              Bytes(254, 0x11),
                              Bytes(255, 0x22),
                              Bytes(600, 0x33),
                              Bytes(300, 0)};
  for (int i = 0; i < 200; ++i) {
    Bytes p(rng() % 400);
    for (auto& b : p) b = static_cast<std::uint8_t>(rng() % 4 == 0 ? 0 : rng());
    cases.push_back(p);
  }
  for (const Bytes& p : cases) {
    Bytes enc(cobs::max_encoded_size(p.size()));
    const auto n = cobs::encode(p, enc);
    ASSERT_TRUE(n.has_value());
    ASSERT_LE(*n, cobs::max_encoded_size(p.size()));
    enc.resize(*n);
    EXPECT_EQ(std::count(enc.begin(), enc.end(), 0), 0) << p.size();
    Bytes dec(p.size() + 1);
    const auto m = cobs::decode(enc, dec);
    ASSERT_TRUE(m.has_value()) << p.size();
    dec.resize(*m);
    EXPECT_EQ(dec, p);
  }
}

TEST(Cobs, KnownVectorsMatchThePaper) {
  // Cheshire & Baker's examples (and the common test vectors of the scheme).
  const auto enc = [](const Bytes& p) {
    Bytes out(cobs::max_encoded_size(p.size()));
    out.resize(*cobs::encode(p, out));
    return out;
  };
  EXPECT_EQ(enc({0x00}), (Bytes{0x01, 0x01}));
  EXPECT_EQ(enc({0x00, 0x00}), (Bytes{0x01, 0x01, 0x01}));
  EXPECT_EQ(enc({0x11, 0x22, 0x00, 0x33}), (Bytes{0x03, 0x11, 0x22, 0x02, 0x33}));
  EXPECT_EQ(enc({0x11, 0x00, 0x00, 0x00}), (Bytes{0x02, 0x11, 0x01, 0x01, 0x01}));
}

TEST(Cobs, MalformedEncodingsAndSmallBuffersAreRefused) {
  Bytes out(16);
  EXPECT_EQ(cobs::decode(Bytes{}, out).error(), dosekit::flight::Status::malformed);
  EXPECT_EQ(cobs::decode(Bytes{0x03, 0x11}, out).error(), dosekit::flight::Status::malformed);
  EXPECT_EQ(cobs::decode(Bytes{0x03, 0x11, 0x00}, out).error(), dosekit::flight::Status::malformed);
  Bytes tiny(1);
  EXPECT_EQ(cobs::decode(Bytes{0x03, 0x11, 0x22}, tiny).error(),
            dosekit::flight::Status::buffer_too_small);
  EXPECT_EQ(cobs::encode_frame(Bytes(10, 1), tiny).error(),
            dosekit::flight::Status::buffer_too_small);
}

TEST(Cobs, TheDeframerResynchronisesAfterDroppedAndCorruptedBytes) {
  const Bytes a = {0x10, 0x00, 0x20, 0x30}, b = {0x00, 0x00, 0x41}, c = {0x55, 0x66};
  cobs::Deframer<64> d;
  // Clean stream, with idle delimiters between frames.
  Bytes s = frame(a);
  s.push_back(0);
  Bytes fb = frame(b);
  s.insert(s.end(), fb.begin(), fb.end());
  EXPECT_EQ(deframe(d, s), (std::vector<Bytes>{a, b}));

  // The first frame loses a byte in the middle: at most that frame is lost (a malformed frame
  // or a wrong packet the CRC would reject), the next one arrives intact.
  for (std::size_t cut = 1; cut + 1 < frame(a).size(); ++cut) {
    Bytes lossy = frame(a);
    lossy.erase(lossy.begin() + static_cast<std::ptrdiff_t>(cut));
    const Bytes fc = frame(c);
    lossy.insert(lossy.end(), fc.begin(), fc.end());
    const auto got = deframe(d, lossy);
    ASSERT_FALSE(got.empty()) << cut;
    EXPECT_EQ(got.back(), c) << cut;
  }
  // Every single-bit flip in a frame, delimiters included, leaves the next frame intact.
  const Bytes fa = frame(a);
  for (std::size_t i = 0; i < fa.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      Bytes bad = fa;
      bad[i] = static_cast<std::uint8_t>(bad[i] ^ (1u << bit));
      const Bytes fc = frame(c);
      bad.insert(bad.end(), fc.begin(), fc.end());
      cobs::Deframer<64> fresh;
      const auto got = deframe(fresh, bad);
      ASSERT_FALSE(got.empty()) << i << ":" << bit;
      EXPECT_EQ(got.back(), c) << i << ":" << bit;
    }
  }
}

TEST(Cobs, AnOverlongFrameIsReportedOnceAndTheNextOneDecodes) {
  cobs::Deframer<8> d;
  Bytes s(40, 0x7F);  // no delimiter for 40 bytes: more than the capacity
  s.push_back(0);
  const Bytes fc = frame({0x01, 0x02, 0x03});
  s.insert(s.end(), fc.begin(), fc.end());
  int malformed = 0;
  const auto got = deframe(d, s, &malformed);
  EXPECT_EQ(malformed, 1);
  EXPECT_EQ(got, (std::vector<Bytes>{{0x01, 0x02, 0x03}}));
}
