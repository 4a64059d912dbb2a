// CRC-16-CCITT (poly 0x1021, MSB first): a 256-entry table built at compile time.
#include "dosekit/flight/crc16.hpp"

#include <array>

namespace dosekit::flight {
namespace {

constexpr std::uint16_t kPoly = 0x1021;

constexpr std::uint16_t crc_step_bitwise(std::uint16_t crc, std::uint8_t byte) noexcept {
  crc = static_cast<std::uint16_t>(crc ^ static_cast<std::uint16_t>(byte << 8));
  for (int bit = 0; bit < 8; ++bit) {
    const bool top = (crc & 0x8000U) != 0;
    crc = static_cast<std::uint16_t>(crc << 1);
    if (top) crc = static_cast<std::uint16_t>(crc ^ kPoly);
  }
  return crc;
}

constexpr std::array<std::uint16_t, 256> make_table() noexcept {
  std::array<std::uint16_t, 256> t{};
  for (std::size_t i = 0; i < t.size(); ++i) {
    t[i] = crc_step_bitwise(0, static_cast<std::uint8_t>(i));
  }
  return t;
}

constexpr std::array<std::uint16_t, 256> kTable = make_table();  // 512 bytes of .rodata

}  // namespace

std::uint16_t crc16_ccitt(std::span<const std::uint8_t> data, std::uint16_t init) noexcept {
  std::uint16_t crc = init;
  for (const std::uint8_t byte : data) {
    const auto index = static_cast<std::uint8_t>((crc >> 8) ^ byte);
    crc = static_cast<std::uint16_t>((crc << 8) ^ kTable[index]);
  }
  return crc;
}

std::uint16_t crc16_ccitt_bitwise(std::span<const std::uint8_t> data, std::uint16_t init) noexcept {
  std::uint16_t crc = init;
  for (const std::uint8_t byte : data) crc = crc_step_bitwise(crc, byte);
  return crc;
}

}  // namespace dosekit::flight
