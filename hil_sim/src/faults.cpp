// Link fault injection (see faults.hpp).
#include "dosekit/hil/faults.hpp"

#include <cmath>
#include <stdexcept>

namespace dosekit::hil {

FaultInjector::FaultInjector(FaultConfig config, std::uint64_t seed, std::uint64_t stream)
    : m_cfg(config), m_rng(seed, 100 + stream) {
  for (double p : {m_cfg.drop_p, m_cfg.duplicate_p, m_cfg.reorder_p, m_cfg.corrupt_p}) {
    if (!(p >= 0.0 && p <= 1.0))
      throw std::invalid_argument("fault probabilities must be in [0, 1]");
  }
}

std::vector<Bytes> FaultInjector::apply(Bytes packet) {
  ++m_counts.packets_in;
  // Fixed number of draws per packet: the fault pattern of a seed is stable.
  const bool drop = m_rng.bernoulli(m_cfg.drop_p);
  const bool corrupt = m_rng.bernoulli(m_cfg.corrupt_p);
  const bool dup = m_rng.bernoulli(m_cfg.duplicate_p);
  const bool reorder = m_rng.bernoulli(m_cfg.reorder_p);
  const std::uint64_t bit = m_rng.next();
  std::vector<Bytes> out;
  if (drop) {
    ++m_counts.dropped;
    return out;
  }
  if (corrupt && !packet.empty()) {
    ++m_counts.corrupted;
    const std::uint64_t nbits = packet.size() * 8u;
    const std::uint64_t b = bit % nbits;
    packet[b / 8] = static_cast<std::uint8_t>(packet[b / 8] ^ (1u << (b % 8)));
  }
  if (reorder && !m_held) {
    ++m_counts.reordered;
    m_held = std::move(packet);
    return out;
  }
  out.push_back(packet);
  if (dup) {
    ++m_counts.duplicated;
    out.push_back(packet);
  }
  if (m_held) {
    out.push_back(std::move(*m_held));
    m_held.reset();
  }
  return out;
}

std::optional<Bytes> FaultInjector::flush() {
  auto h = std::move(m_held);
  m_held.reset();
  return h;
}

}  // namespace dosekit::hil
