// Compares eval_golden() (fix64_golden_eval.hpp) on this target against the sequence the host
// generated (fix64_golden.hpp): the same raw bits on x86-64, aarch64 and the Cortex-M7.
// Freestanding-safe (no heap, no exceptions, no I/O).
#pragma once

#include <cstddef>
#include <cstdint>

#include "fix64_golden.hpp"
#include "fix64_golden_eval.hpp"

namespace dosekit::vectors {

struct GoldenTally {
  unsigned passed = 0;
  unsigned failed = 0;
  std::size_t count = 0;                  ///< values produced on this target
  std::size_t first_mismatch = SIZE_MAX;  ///< index of the first differing value
  const char* first_label = nullptr;      ///< its label
};

inline GoldenTally check_golden() noexcept {
  GoldenTally t;
  constexpr std::size_t n = sizeof(kFix64Golden) / sizeof(kFix64Golden[0]);
  eval_golden([&t](const char* label, std::int64_t value) {
    const bool ok = t.count < n && kFix64Golden[t.count] == value;
    if (ok) {
      ++t.passed;
    } else {
      ++t.failed;
      if (t.first_label == nullptr) {
        t.first_mismatch = t.count;
        t.first_label = label;
      }
    }
    ++t.count;
  });
  if (t.count != n) {  // a value missing or added is a mismatch too
    ++t.failed;
    if (t.first_label == nullptr) {
      t.first_mismatch = t.count;
      t.first_label = "number of values";
    }
  }
  return t;
}

}  // namespace dosekit::vectors
