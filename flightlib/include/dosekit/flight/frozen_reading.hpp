// Stuck-at check of a noisy sensor: a reading that repeats bit for bit `repeat_limit` times in
// a row is frozen (a held ADC register, a dead bridge, a replayed frame), not data. Feed it the
// valid readings only; an invalid one neither counts nor breaks a run.
//
// Choosing repeat_limit: for Gaussian noise sigma quantised with an LSB q, two independent
// readings of a constant truth agree with probability p ~ q / (2 sqrt(pi) sigma) (sigma >> q;
// p = 0.14 at sigma = 2 q, the HIL load cell), so a run of L identical readings happens by chance
// with probability p^(L-1) per reading: L = 12 gives 4e-10, i.e. < 1e-4 per hour at 50 Hz.
// A flowing dose moves the truth and makes repeats rarer still.
// Context: one task; no heap, O(1) per call. T = float or double (the comparison is exact).
#pragma once

#include <cstdint>

#include "dosekit/flight/status.hpp"

namespace dosekit::flight {

template <class T>
class FrozenReading {
 public:
  /// invalid_parameter unless repeat_limit >= 2. Resets the run.
  [[nodiscard]] Status configure(std::uint16_t repeat_limit) noexcept {
    m_limit = 0;
    reset();
    if (repeat_limit < 2) return Status::invalid_parameter;
    m_limit = repeat_limit;
    return Status::ok;
  }

  /// One valid reading. True when it is the repeat_limit-th identical reading in a row, and
  /// for every identical one after it; false before configure().
  [[nodiscard]] bool frozen(T reading) noexcept {
    if (m_limit == 0) return false;
    if (m_run > 0 && reading == m_last) {
      if (m_run < m_limit) ++m_run;  // saturates: no wrap however long it stays frozen
    } else {
      m_run = 1;
      m_last = reading;
    }
    return m_run >= m_limit;
  }

  void reset() noexcept { m_run = 0; }
  [[nodiscard]] std::uint16_t run() const noexcept { return m_run; }

 private:
  std::uint16_t m_limit = 0;
  std::uint16_t m_run = 0;
  T m_last{};
};

}  // namespace dosekit::flight
