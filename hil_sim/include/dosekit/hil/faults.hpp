// Link fault injection: lost, duplicated, reordered and corrupted packets, seeded.
// One injector per direction; each packet handed in comes out zero, one or more times.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "dosekit/hil/rng.hpp"

namespace dosekit::hil {

using Bytes = std::vector<std::uint8_t>;

struct FaultConfig {
  double drop_p = 0.0;       ///< packet lost
  double duplicate_p = 0.0;  ///< packet sent twice
  double reorder_p = 0.0;    ///< packet held back and sent after the next one
  double corrupt_p = 0.0;    ///< one bit flipped (CRC-16 catches every single-bit error)
  [[nodiscard]] bool any() const {
    return drop_p > 0 || duplicate_p > 0 || reorder_p > 0 || corrupt_p > 0;
  }
};

struct FaultCounts {
  std::uint64_t packets_in = 0;
  std::uint64_t dropped = 0;
  std::uint64_t duplicated = 0;
  std::uint64_t reordered = 0;
  std::uint64_t corrupted = 0;
};

class FaultInjector {
 public:
  /// Throws std::invalid_argument for a probability outside [0, 1].
  FaultInjector(FaultConfig config, std::uint64_t seed, std::uint64_t stream);

  /// The packets to put on the wire now, in order, for `packet`.
  [[nodiscard]] std::vector<Bytes> apply(Bytes packet);
  /// A packet still held back for reordering (end of run), if any.
  [[nodiscard]] std::optional<Bytes> flush();
  [[nodiscard]] const FaultCounts& counts() const { return m_counts; }

 private:
  FaultConfig m_cfg;
  Rng m_rng;
  std::optional<Bytes> m_held;
  FaultCounts m_counts;
};

}  // namespace dosekit::hil
