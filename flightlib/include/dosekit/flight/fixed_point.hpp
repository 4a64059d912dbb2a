// Fix64: signed Q31.32 fixed point in an int64_t, the fixed-point scalar of flightlib.
// Why not libfixmath's Q16.16: its LSB (1.5e-5) cannot hold SI lengths of 10 um or flow rates
// of 1e-4 m^2/s to 1e-3; Q31.32 has LSB 2.3e-10 and range +-2.1e9 (docs/models.md).
// Portable to 32-bit Arm without __int128: the 64x64->128 multiply uses 32-bit limbs, division
// is a two-digit long division in base 2^32 over 32/32-bit hardware divides (Hacker's Delight
// divlu), sqrt an 8-step digit-by-digit root refined by three Karatsuba square-root steps
// (Zimmermann 1999); both exact, with a fixed worst case. No floating point inside the arithmetic;
// from_double/to_double exist for configuration and tests only. Overflow, division by zero and sqrt
// of a negative give NaR ("not a real", raw INT64_MIN), which propagates through every operation
// like NaN; is_finite() is false for it and every model entry point turns it into Status::overflow.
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

  // Division and square root below are exact integer algorithms with a fixed worst case: the
  // same raw bits on every target (they are checked against a 128-bit reference in
  // tests/flightlib/test_fixed_point.cpp). The only divisions are 32/32-bit ones (one `udiv`
  // on the Cortex-M7, no library call).

  /// Quotient and remainder of (u1 * 2^32 + u0) / v for v in [2^31, 2^32) and u1 < v
  /// (so the quotient fits 32 bits): Hacker's Delight `divlu` in base 2^16 (two quotient digits,
  /// each estimated from the divisor's top half and corrected at most twice).
  [[nodiscard]] static constexpr std::uint32_t div_64_32(std::uint32_t u1, std::uint32_t u0,
                                                         std::uint32_t v,
                                                         std::uint32_t& r) noexcept {
    constexpr std::uint32_t b = 0x10000u;
    const std::uint32_t vn1 = v >> 16;
    const std::uint32_t vn0 = v & 0xffffu;
    const std::uint32_t un1 = u0 >> 16;
    const std::uint32_t un0 = u0 & 0xffffu;
    std::uint32_t q1 = u1 / vn1;  // < 2^17: u1 < v < (vn1 + 1) 2^16, vn1 >= 2^15
    std::uint32_t rhat = u1 - q1 * vn1;
    for (int k = 0; k < 2 && (q1 >= b || q1 * vn0 > (rhat << 16) + un1); ++k) {
      --q1;
      rhat += vn1;
      if (rhat >= b) break;
    }
    const std::uint32_t un21 = (u1 << 16) + un1 - q1 * v;  // exact remainder, < v (mod 2^32)
    std::uint32_t q0 = un21 / vn1;
    rhat = un21 - q0 * vn1;
    for (int k = 0; k < 2 && (q0 >= b || q0 * vn0 > (rhat << 16) + un0); ++k) {
      --q0;
      rhat += vn1;
      if (rhat >= b) break;
    }
    r = (un21 << 16) + un0 - q0 * v;
    return (q1 << 16) | q0;
  }

  /// floor(n / v) and n mod v for v in [2^31, 2^32) and n < (v + 1) 2^32: the quotient may
  /// reach 2^32 + 1, so it is returned in 64 bits.
  [[nodiscard]] static constexpr std::uint64_t div_wide_32(std::uint64_t n, std::uint32_t v,
                                                           std::uint64_t& r) noexcept {
    std::uint64_t top = 0;
    if ((n >> 32) >= v) {  // at most once: n - v 2^32 < 2^32 + ... has a zero high word
      n -= static_cast<std::uint64_t>(v) << 32;
      top = std::uint64_t{1} << 32;
    }
    std::uint32_t r32 = 0;
    const std::uint32_t q =
        div_64_32(static_cast<std::uint32_t>(n >> 32), static_cast<std::uint32_t>(n), v, r32);
    r = r32;
    return top + q;
  }

  [[nodiscard]] static constexpr int clz64(std::uint64_t x) noexcept {  // x != 0
    const auto hi = static_cast<std::uint32_t>(x >> 32);
    return hi != 0 ? __builtin_clz(hi) : 32 + __builtin_clz(static_cast<std::uint32_t>(x));
  }

  /// round((n << 32) / d) for magnitudes n < 2^63, 1 <= d < 2^63; a value > INT64_MAX when the
  /// result does not fit. Hacker's Delight `divlu` (128/64 bits) in base 2^32: the divisor is
  /// normalised to its top bit, each of the two 32-bit quotient digits is estimated by
  /// div_wide_32 from the divisor's top word and corrected at most twice.
  // Out of line (one copy per image): the inlined form grew each model's flash by ~3 KiB and
  // its stack by the helpers' frame at every call site.
  [[nodiscard, gnu::noinline]] static constexpr std::uint64_t div_magnitude(
      std::uint64_t n, std::uint64_t d) noexcept {
    constexpr std::uint64_t b = std::uint64_t{1} << 32;
    constexpr std::uint64_t kLow = 0xffffffffu;
    const std::uint64_t u1 = n >> 32;  // dividend (u1, u0) = n * 2^32
    const std::uint64_t u0 = n << 32;
    if (u1 >= d) return ~std::uint64_t{0};  // quotient >= 2^64
    const int s = clz64(d);
    const std::uint64_t v = d << s;
    const auto vn1 = static_cast<std::uint32_t>(v >> 32);
    const std::uint64_t vn0 = v & kLow;
    const std::uint64_t un32 = s == 0 ? u1 : (u1 << s) | (u0 >> (64 - s));
    const std::uint64_t un10 = u0 << s;
    const std::uint64_t un1 = un10 >> 32;
    const std::uint64_t un0 = un10 & kLow;
    std::uint64_t rhat = 0;
    std::uint64_t q1 = div_wide_32(un32, vn1, rhat);  // un32 < v, so q1 <= 2^32 + 1
    for (int k = 0; k < 2 && (q1 >= b || q1 * vn0 > (rhat << 32) + un1); ++k) {
      --q1;
      rhat += vn1;
      if (rhat >= b) break;
    }
    const std::uint64_t un21 = (un32 << 32) + un1 - q1 * v;  // remainder < v (mod 2^64)
    std::uint64_t q0 = div_wide_32(un21, vn1, rhat);
    for (int k = 0; k < 2 && (q0 >= b || q0 * vn0 > (rhat << 32) + un0); ++k) {
      --q0;
      rhat += vn1;
      if (rhat >= b) break;
    }
    const std::uint64_t rem = ((un21 << 32) + un0 - q0 * v) >> s;  // < d
    const std::uint64_t q = (q1 << 32) + q0;
    if (rem >= d - rem) {  // 2*rem >= d without overflow: round half up
      if (q == ~std::uint64_t{0}) return q;
      return q + 1;
    }
    return q;
  }

  /// floor(sqrt(w)) and w - root^2 for w in [2^14, 2^16): 8 steps of the digit-by-digit method.
  [[nodiscard]] static constexpr std::uint32_t sqrtrem_16(std::uint32_t w,
                                                          std::uint32_t& rem) noexcept {
    std::uint32_t root = 0;
    std::uint32_t r = 0;
    for (int pair = 7; pair >= 0; --pair) {
      r = (r << 2) | ((w >> (2 * pair)) & 3u);  // r <= 2 root + 1 < 2^9
      const std::uint32_t trial = (root << 2) | 1u;
      root <<= 1;
      if (r >= trial) {
        r -= trial;
        root |= 1u;
      }
    }
    rem = r;
    return root;
  }

  // Zimmermann's Karatsuba square root (P. Zimmermann, "Karatsuba Square Root", INRIA RR-3805,
  // 1999), one step: for N = a3 b^3 + a2 b^2 + a1 b + a0 with a3 >= b/4 and (s', r') the root
  // and remainder of a3 b + a2, q = floor((r' b + a1) / (2 s')), u its remainder,
  // s = s' b + q, r = u b + a0 - q^2; if r < 0, s - 1 and r + 2 s - 1 are the root and
  // remainder of N. r' <= 2 s' and q <= b.

  /// Root and remainder of w in [2^30, 2^32) (b = 2^8 over sqrtrem_16).
  [[nodiscard]] static constexpr std::uint32_t sqrtrem_32(std::uint32_t w,
                                                          std::uint32_t& rem) noexcept {
    std::uint32_t rp = 0;
    const std::uint32_t sp = sqrtrem_16(w >> 16, rp);  // [2^7, 2^8)
    const std::uint32_t a1 = (w >> 8) & 0xffu;
    const std::uint32_t a0 = w & 0xffu;
    // floor((r' 2^8 + a1) / (2 s')) = floor((r' 2^7 + floor(a1 / 2)) / s').
    const std::uint32_t half = (rp << 7) | (a1 >> 1);
    const std::uint32_t q = half / sp;
    const std::uint32_t u = 2u * (half - q * sp) + (a1 & 1u);
    std::uint32_t s = (sp << 8) + q;
    const auto r = static_cast<std::int32_t>((u << 8) + a0) - static_cast<std::int32_t>(q * q);
    if (r < 0) {
      rem = static_cast<std::uint32_t>(r + static_cast<std::int32_t>(2u * s - 1u));
      return s - 1u;
    }
    rem = static_cast<std::uint32_t>(r);
    return s;
  }

  /// Root and remainder of w in [2^62, 2^64) (b = 2^16 over sqrtrem_32); remainder <= 2 root.
  [[nodiscard]] static constexpr std::uint32_t sqrtrem_64(std::uint64_t w,
                                                          std::uint64_t& rem) noexcept {
    std::uint32_t rp = 0;
    const std::uint32_t sp = sqrtrem_32(static_cast<std::uint32_t>(w >> 32), rp);  // [2^15, 2^16)
    const auto a1 = static_cast<std::uint32_t>(w >> 16) & 0xffffu;
    const auto a0 = static_cast<std::uint32_t>(w) & 0xffffu;
    // r' <= 2 s' < 2^17, so r' 2^15 + floor(a1 / 2) < 2^32.
    const std::uint32_t half = (rp << 15) | (a1 >> 1);
    const std::uint32_t q = half / sp;  // <= 2^16
    const std::uint64_t u = 2u * (half - q * sp) + (a1 & 1u);
    const std::uint64_t s = (static_cast<std::uint64_t>(sp) << 16) + q;
    const auto r = static_cast<std::int64_t>((u << 16) + a0) -
                   static_cast<std::int64_t>(static_cast<std::uint64_t>(q) * q);
    if (r < 0) {
      rem = static_cast<std::uint64_t>(r + static_cast<std::int64_t>(2u * s - 1u));
      return static_cast<std::uint32_t>(s - 1u);
    }
    rem = static_cast<std::uint64_t>(r);
    return static_cast<std::uint32_t>(s);  // s < 2^32 since w < 2^64
  }

  /// round(sqrt(x * 2^32)) for x < 2^63. x 2^32 is shifted left by an even amount 2k so that
  /// it reads hi * 2^64 with hi in [2^62, 2^64) (the low 64 bits are zero: x has at most 63
  /// significant bits); one Karatsuba step over sqrtrem_64(hi) (b = 2^32, a1 = a0 = 0) gives
  /// floor(sqrt(hi 2^64)), and floor(sqrt(x 2^32)) is that shifted right by k.
  [[nodiscard, gnu::noinline]] static constexpr std::uint64_t isqrt_q32(std::uint64_t x) noexcept {
    if (x == 0) return 0;
    const int z = clz64(x);                      // >= 1
    const int shift = (64 + z) & ~1;             // total left shift of x: 2k + 32, even, >= 64
    const std::uint64_t hi = x << (shift - 64);  // in [2^62, 2^64)
    const int k = (shift - 32) / 2;              // >= 16
    std::uint64_t rp = 0;
    const std::uint64_t sp = sqrtrem_64(hi, rp);  // [2^31, 2^32), r' <= 2 s' < 2^33
    // q = floor(r' 2^32 / (2 s')) = floor(r' 2^31 / s'), with r' 2^31 < 2^64 <= (s' + 1) 2^32.
    std::uint64_t u_half = 0;
    const std::uint64_t q = div_wide_32(rp << 31, static_cast<std::uint32_t>(sp), u_half);
    const std::uint64_t u = 2u * u_half;  // remainder of r' 2^32 by 2 s', < 2^33
    // r = u 2^32 - q^2 < 0 (q <= 2^32): then the root is s' 2^32 + q - 1.
    const bool negative = (u >> 32) == 0 && ((q >> 32) != 0 || (u << 32) < q * q);
    const std::uint64_t root_n = (sp << 32) + q - (negative ? 1u : 0u);  // floor sqrt(hi 2^64)
    const std::uint64_t root = root_n >> k;                              // < 2^48
    // x 2^32 - root^2 is in [0, 2 root] < 2^49: exact in wrapping 64-bit arithmetic. Round up
    // when it exceeds root (value >= (root + 1/2)^2).
    const std::uint64_t rem = (x << 32) - root * root;
    return rem > root ? root + 1 : root;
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
