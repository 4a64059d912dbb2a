// CRC-16-CCITT (CCSDS/ECSS): check value, table vs bitwise cross-check, chaining, error detection.
#include "dosekit/flight/crc16.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <random>
#include <vector>

namespace {

using dosekit::flight::crc16_ccitt;
using dosekit::flight::crc16_ccitt_bitwise;

std::vector<std::uint8_t> bytes(const char* s) {
  std::vector<std::uint8_t> v;
  for (; *s != 0; ++s) v.push_back(static_cast<std::uint8_t>(*s));
  return v;
}

TEST(Crc16, CheckValueOfTheNineDigitsIs29B1) {
  // The catalogued check value of CRC-16/CCITT-FALSE (= CCSDS/ECSS CRC) for "123456789".
  // A reflected variant (0x6F91, KERMIT-like) or a zero init (XMODEM, 0x31C3) would fail here.
  EXPECT_EQ(crc16_ccitt(bytes("123456789")), 0x29B1);
  EXPECT_EQ(crc16_ccitt_bitwise(bytes("123456789")), 0x29B1);
}

TEST(Crc16, EmptyInputReturnsTheInitialValue) {
  EXPECT_EQ(crc16_ccitt({}), 0xFFFF);
  EXPECT_EQ(crc16_ccitt({}, 0x1234), 0x1234);
}

TEST(Crc16, SingleZeroByteMatchesHandShiftedValue) {
  // 0xFFFF ^ (0x00 << 8) = 0xFFFF; eight shifts with poly 0x1021 give 0xE1F0 (worked by hand:
  // each of the eight steps has the top bit set for the first bits of 0xFFFF).
  const std::array<std::uint8_t, 1> zero{0};
  EXPECT_EQ(crc16_ccitt(zero), 0xE1F0);
}

TEST(Crc16, TableDrivenFormAgreesWithBitwiseFormOnRandomData) {
  std::mt19937 rng(4242);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::uint8_t> data(static_cast<std::size_t>(rng() % 300));
    for (auto& b : data) b = static_cast<std::uint8_t>(rng());
    ASSERT_EQ(crc16_ccitt(data), crc16_ccitt_bitwise(data)) << "trial " << trial;
  }
}

TEST(Crc16, ChainingTwoPiecesEqualsOneCall) {
  auto all = bytes("dosing station under low gravity");
  std::span<const std::uint8_t> s(all);
  const auto first = crc16_ccitt(s.first(10));
  EXPECT_EQ(crc16_ccitt(s.subspan(10), first), crc16_ccitt(s));
}

TEST(Crc16, EverySingleBitFlipChangesTheCrc) {
  auto data = bytes("SPACEPACKET-0123");
  const auto ref = crc16_ccitt(data);
  for (std::size_t i = 0; i < data.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      data[i] = static_cast<std::uint8_t>(data[i] ^ (1U << bit));
      EXPECT_NE(crc16_ccitt(data), ref) << "byte " << i << " bit " << bit;
      data[i] = static_cast<std::uint8_t>(data[i] ^ (1U << bit));
    }
  }
}

}  // namespace
