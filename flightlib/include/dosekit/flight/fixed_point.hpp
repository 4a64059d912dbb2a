// Fix64: signed Q31.32 fixed point in an int64_t, the fixed-point scalar of flightlib.
// Why not libfixmath's Q16.16: its LSB (1.5e-5) cannot hold SI lengths of 10 um or flow rates
// of 1e-4 m^2/s to 1e-3; Q31.32 has LSB 2.3e-10 and range +-2.1e9 (docs/models.md).
// Portable to 32-bit Arm without __int128: the 64x64->128 multiply uses 32-bit limbs, division
// is a bounded (96-step) shift-subtract long division, sqrt a bounded (48-step) digit-by-digit
// integer method. No floating point inside the arithmetic; from_double/to_double exist for
// configuration and tests only.
// Overflow, division by zero and sqrt of a negative give NaR ("not a real", raw INT64_MIN),
// which propagates through every operation like NaN; is_finite() is false for it and every
// model entry point turns it into Status::overflow.
// Context: pure value type, any thread, reentrant, ISR-safe.
#pragma once

#include <cstdint>

namespace dosekit::flight {

class Fix64 {
 public:
  static constexpr int kFracBits = 32;
  static constexpr std::int64_t kOneRaw = std::int64_t{1} << kFracBits;
  static constexpr std::int64_t kNaRRaw = INT64_MIN;  ///< NaR: overflow / invalid result
  static constexpr std::int64_t kMaxRaw = INT64_MAX;

  constexpr Fix64() noexcept = default;
  /// Exact integer value; |v| < 2^31 always fits.
  constexpr explicit Fix64(int v) noexcept : m_raw(static_cast<std::int64_t>(v) * kOneRaw) {}

  [[nodiscard]] static constexpr Fix64 from_raw(std::int64_t raw) noexcept {
    Fix64 f;
    f.m_raw = raw;
    return f;
  }
  [[nodiscard]] static constexpr Fix64 nar() noexcept { return from_raw(kNaRRaw); }
  [[nodiscard]] constexpr std::int64_t raw() const noexcept { return m_raw; }
  [[nodiscard]] constexpr bool is_nar() const noexcept { return m_raw == kNaRRaw; }

  /// Nearest Q31.32 value; NaN, inf and out-of-range values give NaR. Configuration/tests only.
  [[nodiscard]] static constexpr Fix64 from_double(double x) noexcept {
    if (!(x == x)) return nar();  // NaN
    const double scaled = x * 4294967296.0;
    // 9.2233720368547758e18 = 2^63: anything at or beyond it cannot be represented.
    if (!(scaled < 9.2233720368547758e18) || !(scaled > -9.2233720368547758e18)) return nar();
    const double rounded = scaled >= 0.0 ? scaled + 0.5 : scaled - 0.5;
    const auto r = static_cast<std::int64_t>(rounded);  // truncation of the +-0.5 shifted value
    return r == kNaRRaw ? nar() : from_raw(r);
  }
  /// Exact for |raw| < 2^53, otherwise nearest double. NaR gives a quiet NaN.
  [[nodiscard]] constexpr double to_double() const noexcept {
    if (is_nar()) return __builtin_nan("");
    return static_cast<double>(m_raw) / 4294967296.0;
  }

  [[nodiscard]] constexpr Fix64 operator-() const noexcept {
    return is_nar() ? nar() : from_raw(-m_raw);  // -INT64_MAX is representable
  }
  [[nodiscard]] friend constexpr Fix64 operator+(Fix64 a, Fix64 b) noexcept {
    if (a.is_nar() || b.is_nar()) return nar();
    std::int64_t r = 0;
    if (__builtin_add_overflow(a.m_raw, b.m_raw, &r) || r == kNaRRaw) return nar();
    return from_raw(r);
  }
  [[nodiscard]] friend constexpr Fix64 operator-(Fix64 a, Fix64 b) noexcept {
    if (a.is_nar() || b.is_nar()) return nar();
    std::int64_t r = 0;
    if (__builtin_sub_overflow(a.m_raw, b.m_raw, &r) || r == kNaRRaw) return nar();
    return from_raw(r);
  }
  /// Rounded to nearest (ties away from zero).
  [[nodiscard]] friend constexpr Fix64 operator*(Fix64 a, Fix64 b) noexcept {
    if (a.is_nar() || b.is_nar()) return nar();
    const bool negative = (a.m_raw < 0) != (b.m_raw < 0);
    const std::uint64_t mag = mul_magnitude(magnitude(a.m_raw), magnitude(b.m_raw));
    if (mag > static_cast<std::uint64_t>(kMaxRaw)) return nar();
    const auto r = static_cast<std::int64_t>(mag);
    return from_raw(negative ? -r : r);
  }
  /// Rounded to nearest; division by zero gives NaR.
  [[nodiscard]] friend constexpr Fix64 operator/(Fix64 a, Fix64 b) noexcept {
    if (a.is_nar() || b.is_nar() || b.m_raw == 0) return nar();
    const bool negative = (a.m_raw < 0) != (b.m_raw < 0);
    const std::uint64_t mag = div_magnitude(magnitude(a.m_raw), magnitude(b.m_raw));
    if (mag > static_cast<std::uint64_t>(kMaxRaw)) return nar();
    const auto r = static_cast<std::int64_t>(mag);
    return from_raw(negative ? -r : r);
  }
  constexpr Fix64& operator+=(Fix64 b) noexcept { return *this = *this + b; }
  constexpr Fix64& operator-=(Fix64 b) noexcept { return *this = *this - b; }
  constexpr Fix64& operator*=(Fix64 b) noexcept { return *this = *this * b; }
  constexpr Fix64& operator/=(Fix64 b) noexcept { return *this = *this / b; }

  // Comparisons on the raw value. NaR compares below everything (callers check is_finite first).
  friend constexpr bool operator==(Fix64 a, Fix64 b) noexcept { return a.m_raw == b.m_raw; }
  friend constexpr bool operator!=(Fix64 a, Fix64 b) noexcept { return a.m_raw != b.m_raw; }
  friend constexpr bool operator<(Fix64 a, Fix64 b) noexcept { return a.m_raw < b.m_raw; }
  friend constexpr bool operator>(Fix64 a, Fix64 b) noexcept { return a.m_raw > b.m_raw; }
  friend constexpr bool operator<=(Fix64 a, Fix64 b) noexcept { return a.m_raw <= b.m_raw; }
  friend constexpr bool operator>=(Fix64 a, Fix64 b) noexcept { return a.m_raw >= b.m_raw; }

  /// Square root rounded to nearest; negative gives NaR.
  [[nodiscard]] friend constexpr Fix64 sqrt(Fix64 x) noexcept {
    if (x.is_nar() || x.m_raw < 0) return nar();
    return from_raw(static_cast<std::int64_t>(isqrt_q32(static_cast<std::uint64_t>(x.m_raw))));
  }

 private:
  [[nodiscard]] static constexpr std::uint64_t magnitude(std::int64_t v) noexcept {
    return v < 0 ? static_cast<std::uint64_t>(-v) : static_cast<std::uint64_t>(v);
  }

  static constexpr void add_shifted(std::uint64_t& hi, std::uint64_t& lo,
                                    std::uint64_t m) noexcept {
    const std::uint64_t add = m << 32;
    lo += add;
    hi += (m >> 32) + (lo < add ? 1u : 0u);
  }

  /// (a*b + 2^31) >> 32 for 64-bit magnitudes, via four 32x32->64 partial products.
  /// Returns a value > INT64_MAX (UINT64_MAX) when the result does not fit.
  [[nodiscard]] static constexpr std::uint64_t mul_magnitude(std::uint64_t a,
                                                             std::uint64_t b) noexcept {
    constexpr std::uint64_t kLow = 0xffffffffu;
    const std::uint64_t a0 = a & kLow, a1 = a >> 32, b0 = b & kLow, b1 = b >> 32;
    std::uint64_t lo = a0 * b0;
    std::uint64_t hi = a1 * b1;
    // 128-bit (hi, lo) += m << 32 for each middle product.
    add_shifted(hi, lo, a1 * b0);
    add_shifted(hi, lo, a0 * b1);
    // Round: + 2^31 at the lowest kept bit.
    const std::uint64_t half = std::uint64_t{1} << 31;
    lo += half;
    hi += (lo < half ? 1u : 0u);
    if ((hi >> 32) != 0) return ~std::uint64_t{0};
    return (hi << 32) | (lo >> 32);
  }

  /// round((n << 32) / d) for magnitudes, d != 0: 96 steps of binary long division.
  [[nodiscard]] static constexpr std::uint64_t div_magnitude(std::uint64_t n,
                                                             std::uint64_t d) noexcept {
    std::uint64_t rem = 0;
    std::uint64_t q = 0;
    for (int i = 95; i >= 0; --i) {
      const std::uint64_t bit = i >= 32 ? (n >> (i - 32)) & 1u : 0u;
      // rem < d <= 2^63, so rem << 1 | bit fits in 64 bits.
      rem = (rem << 1) | bit;
      if ((q >> 63) != 0) return ~std::uint64_t{0};  // next shift would lose a bit
      q <<= 1;
      if (rem >= d) {
        rem -= d;
        q |= 1u;
      }
    }
    if (rem >= d - rem) {  // 2*rem >= d without overflow: round half up
      if (q == ~std::uint64_t{0}) return q;
      ++q;
    }
    return q;
  }

  /// round(sqrt(x * 2^32)) for x < 2^63: digit-by-digit over the 96-bit value, 48 steps.
  [[nodiscard]] static constexpr std::uint64_t isqrt_q32(std::uint64_t x) noexcept {
    std::uint64_t root = 0;
    std::uint64_t rem = 0;
    for (int pair = 47; pair >= 0; --pair) {
      const int shift = 2 * pair - 32;  // bit position in x of this pair's low bit
      const std::uint64_t two_bits = shift >= 0 ? (x >> shift) & 3u : 0u;
      rem = (rem << 2) | two_bits;  // rem <= 2*root < 2^50: no overflow
      const std::uint64_t trial = (root << 2) | 1u;
      root <<= 1;
      if (rem >= trial) {
        rem -= trial;
        root |= 1u;
      }
    }
    // value - root^2 = rem; round up when value > root^2 + root (i.e. >= (root + 1/2)^2).
    if (rem > root) ++root;
    return root;
  }

  std::int64_t m_raw = 0;
};

[[nodiscard]] constexpr bool is_finite(Fix64 x) noexcept {
  return !x.is_nar();
}
[[nodiscard]] constexpr Fix64 abs(Fix64 x) noexcept {
  return x < Fix64(0) ? -x : x;
}

}  // namespace dosekit::flight
