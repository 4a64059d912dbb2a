// SysTick bracket of the Cortex-M7 timing images (m7_instructions_image.cpp: mean per call;
// m7_worst_case_image.cpp: worst case per call). Under QEMU with -icount shift=6 every guest
// instruction advances virtual time by 64 ns, and SysTick, clocked by the 25 MHz processor
// clock of MPS2-AN500, ticks 1.6 times per instruction: instructions = ticks * 5 / 8. A call
// is bracketed by two reads of the (down-counting, 24-bit) current value; the cost of a
// bracketed empty call through a function pointer is what the images subtract.
// Bare metal only (the registers are the Armv7-M System Control Space).
#pragma once

#include <cstdint>

namespace dosekit::baremetal {

inline volatile std::uint32_t* const kSystCsr =
    reinterpret_cast<volatile std::uint32_t*>(0xE000E010U);
inline volatile std::uint32_t* const kSystRvr =
    reinterpret_cast<volatile std::uint32_t*>(0xE000E014U);
inline volatile std::uint32_t* const kSystCvr =
    reinterpret_cast<volatile std::uint32_t*>(0xE000E018U);

/// Results are added here so that no call is optimised away.
inline volatile std::int32_t g_sink;

/// Starts SysTick free-running over its full 24-bit range: processor clock, no interrupt.
inline void systick_start() {
  *kSystRvr = 0xFFFFFFU;
  *kSystCvr = 0U;
  *kSystCsr = 5U;
}

[[nodiscard]] inline std::uint32_t systick_now() {
  return *kSystCvr;
}

/// Ticks between two reads (SysTick counts down, 24 bits; at most one wrap).
[[nodiscard]] inline std::uint32_t systick_elapsed(std::uint32_t before, std::uint32_t after) {
  return (before - after) & 0xFFFFFFU;
}

/// The value through a volatile: calls through it cannot be inlined or folded.
template <class F>
F opaque(F f) {
  F volatile p = f;
  return p;
}

/// Counts a Result-like value (has_value()) into g_sink.
template <class R>
void sink(const R& r) {
  g_sink = g_sink + (r.has_value() ? 1 : 2);
}

[[gnu::noinline]] inline int empty_call(int x) {
  return x;
}

/// A bracketed empty call through a function pointer, n times: the mean and the least ticks.
struct EmptyCallTicks {
  std::uint64_t mean = 0;
  std::uint32_t least = 0;
};

[[nodiscard]] inline EmptyCallTicks empty_call_ticks(int n) {
  const auto empty = opaque(&empty_call);
  std::uint64_t sum = 0;
  std::uint32_t least = 0xFFFFFFU;
  for (int i = 0; i < n; ++i) {
    const std::uint32_t before = systick_now();
    g_sink = g_sink + empty(i);
    const std::uint32_t t = systick_elapsed(before, systick_now());
    sum += t;
    if (t < least) least = t;
  }
  return {n > 0 ? sum / static_cast<std::uint64_t>(n) : 0, least};
}

}  // namespace dosekit::baremetal
