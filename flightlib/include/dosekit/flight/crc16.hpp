// CRC-16-CCITT as used by CCSDS Space Packets and ECSS-E-ST-70-41 (PUS): polynomial 0x1021,
// initial value 0xFFFF, no input/output reflection, no final xor. Check value: 0x29B1 for the
// nine ASCII bytes "123456789".
// Context: any (pure function, no state, no heap); safe in an ISR.
#pragma once

#include <cstdint>
#include <span>

namespace dosekit::flight {

/// CRC of `data`, continuing from `init` (pass a previous result to checksum in pieces).
[[nodiscard]] std::uint16_t crc16_ccitt(std::span<const std::uint8_t> data,
                                        std::uint16_t init = 0xFFFF) noexcept;

/// Bit-by-bit reference form (8 shifts per byte). Slower; kept so tests can cross-check the
/// table-driven crc16_ccitt against an independent formulation.
[[nodiscard]] std::uint16_t crc16_ccitt_bitwise(std::span<const std::uint8_t> data,
                                                std::uint16_t init = 0xFFFF) noexcept;

}  // namespace dosekit::flight
