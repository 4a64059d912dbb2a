// Fix64 (Q31.32): exact small cases, then every operation against an exact 128-bit integer
// reference (host __int128, which flightlib itself never uses), then overflow/NaR behaviour.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "dosekit/flight/fixed_point.hpp"
#include "dosekit/flight/scalar.hpp"

using dosekit::flight::Fix64;

namespace {
using i128 = __int128;
using u128 = unsigned __int128;

std::int64_t ref_mul(std::int64_t a, std::int64_t b) {  // round half away from zero
  const bool neg = (a < 0) != (b < 0);
  const u128 p = static_cast<u128>(a < 0 ? -static_cast<i128>(a) : a) *
                 static_cast<u128>(b < 0 ? -static_cast<i128>(b) : b);
  const u128 q = (p + (u128{1} << 31)) >> 32;
  if (q > static_cast<u128>(INT64_MAX)) return INT64_MIN;
  return neg ? -static_cast<std::int64_t>(q) : static_cast<std::int64_t>(q);
}
std::int64_t ref_div(std::int64_t a, std::int64_t b) {  // round half up on the magnitude
  const bool neg = (a < 0) != (b < 0);
  const u128 n = static_cast<u128>(a < 0 ? -static_cast<i128>(a) : a) << 32;
  const u128 d = static_cast<u128>(b < 0 ? -static_cast<i128>(b) : b);
  u128 q = n / d;
  if (2 * (n % d) >= d) ++q;
  if (q > static_cast<u128>(INT64_MAX)) return INT64_MIN;
  return neg ? -static_cast<std::int64_t>(q) : static_cast<std::int64_t>(q);
}
std::int64_t ref_sqrt(std::int64_t x) {  // round(sqrt(x * 2^32))
  const u128 v = static_cast<u128>(x) << 32;
  u128 r = static_cast<u128>(std::sqrt(static_cast<long double>(v)));
  while (r * r > v) --r;
  while ((r + 1) * (r + 1) <= v) ++r;
  if (v - r * r > r) ++r;
  return static_cast<std::int64_t>(r);
}
}  // namespace

TEST(FixedPoint, SmallValuesAreExact) {
  EXPECT_EQ(Fix64(1).raw(), std::int64_t{1} << 32);
  EXPECT_EQ(Fix64::from_double(0.5).raw(), std::int64_t{1} << 31);
  EXPECT_EQ(Fix64(3) * Fix64(2), Fix64(6));
  EXPECT_EQ(Fix64(-3) * Fix64(2), Fix64(-6));
  EXPECT_EQ(Fix64(7) / Fix64(2), Fix64::from_double(3.5));
  EXPECT_EQ(Fix64(-7) / Fix64(2), Fix64::from_double(-3.5));
  EXPECT_EQ(sqrt(Fix64(9)), Fix64(3));
  EXPECT_EQ(sqrt(Fix64::from_double(0.25)), Fix64::from_double(0.5));
  EXPECT_EQ((Fix64(1) / Fix64(3)).raw(), 1431655765);  // round(2^32 / 3)
  EXPECT_DOUBLE_EQ(Fix64::from_double(-2.25).to_double(), -2.25);
  EXPECT_EQ(Fix64(5) - Fix64(7), Fix64(-2));
}

TEST(FixedPoint, ArithmeticIsConstexpr) {
  static_assert(Fix64(3) * Fix64(2) == Fix64(6));
  static_assert(sqrt(Fix64(16)) == Fix64(4));
  static_assert(Fix64(1) / Fix64(4) == Fix64::from_double(0.25));
  static_assert((Fix64(1) / Fix64(0)).is_nar());
  SUCCEED();
}

TEST(FixedPoint, MultiplyDivideAndSqrtMatchAnExact128BitReference) {
  std::mt19937_64 rng(12345);
  // Magnitudes spread over the whole range: random raw values shifted right by 0..62 bits.
  auto draw = [&] {
    const auto v = static_cast<std::int64_t>(rng() >> (1 + rng() % 62));
    return (rng() & 1) != 0 ? -v : v;
  };
  for (int i = 0; i < 50000; ++i) {
    const std::int64_t a = draw();
    const std::int64_t b = draw();
    ASSERT_EQ((Fix64::from_raw(a) * Fix64::from_raw(b)).raw(), ref_mul(a, b)) << a << " * " << b;
    if (b != 0) {
      ASSERT_EQ((Fix64::from_raw(a) / Fix64::from_raw(b)).raw(), ref_div(a, b)) << a << " / " << b;
    }
    const std::int64_t x = a < 0 ? -a : a;
    ASSERT_EQ(sqrt(Fix64::from_raw(x)).raw(), ref_sqrt(x)) << "sqrt " << x;
  }
  // The extreme magnitudes.
  for (const std::int64_t a : {INT64_MAX, -INT64_MAX, std::int64_t{1}, std::int64_t{-1}}) {
    for (const std::int64_t b :
         {INT64_MAX, std::int64_t{1} << 32, std::int64_t{3}, std::int64_t{-1}}) {
      EXPECT_EQ((Fix64::from_raw(a) * Fix64::from_raw(b)).raw(), ref_mul(a, b));
      EXPECT_EQ((Fix64::from_raw(a) / Fix64::from_raw(b)).raw(), ref_div(a, b));
    }
  }
  EXPECT_EQ(sqrt(Fix64::from_raw(INT64_MAX)).raw(), ref_sqrt(INT64_MAX));
}

TEST(FixedPoint, DivisionAndSqrtAreExactWhereTheirDigitEstimatesNeedCorrecting) {
  // The quotient-digit estimates of the division are off (and corrected) when the divisor's low
  // words are near all-ones or zero and the dividend is near a multiple of it; the square root's
  // Karatsuba steps correct when the value is just below a square. Structured cases there, at
  // every normalisation shift.
  std::mt19937_64 rng(777);
  const std::uint64_t lows[] = {0,           1,           2,           0x7fffffffu, 0x80000000u,
                                0xfffffffeu, 0xffffffffu, 0xffff0000u, 0x0000ffffu, 0xffff8000u};
  for (int shift = 0; shift < 63; ++shift) {
    for (const std::uint64_t low : lows) {
      for (const std::uint64_t top : {std::uint64_t{1}, std::uint64_t{0x80000000u},
                                      std::uint64_t{0xffffffffu}, std::uint64_t{0xffff0001u}}) {
        const std::uint64_t wide = (top << 32) | low;
        const auto d = static_cast<std::int64_t>((wide >> (shift + 1)) | 1u);
        for (int j = 0; j < 8; ++j) {
          // n ~ q d / 2^32 for a random q, nudged by a few LSB either way.
          const auto q = static_cast<std::int64_t>(rng() >> (1 + rng() % 63));
          const i128 prod = static_cast<i128>(q) * d;
          const i128 n128 = (prod >> 32) + static_cast<int>(rng() % 5) - 2;
          if (n128 < 0 || n128 > INT64_MAX) continue;
          const auto n = static_cast<std::int64_t>(n128);
          ASSERT_EQ((Fix64::from_raw(n) / Fix64::from_raw(d)).raw(), ref_div(n, d))
              << n << " / " << d;
        }
      }
    }
    // Squares and half-way points (r + 1/2)^2 = r^2 + r + 1/4 around 2^shift.
    const std::uint64_t r0 = (std::uint64_t{1} << (shift / 2 + 16)) + rng() % 1000;
    for (const std::uint64_t r : {r0 - 1, r0, r0 + 1}) {
      for (const int delta : {-1, 0, 1}) {
        for (const std::uint64_t base : {r * r, r * r + r}) {
          const u128 v = static_cast<u128>(base) + delta;  // v = x 2^32, x = v >> 32 (+1)
          for (const u128 x128 : {v >> 32, (v >> 32) + 1}) {
            if (x128 > static_cast<u128>(INT64_MAX)) continue;
            const auto x = static_cast<std::int64_t>(x128);
            ASSERT_EQ(sqrt(Fix64::from_raw(x)).raw(), ref_sqrt(x)) << "sqrt " << x;
          }
        }
      }
    }
  }
  // A dividend whose low quotient digit is estimated two too high (both corrections taken).
  const std::int64_t n2 = 4331064266773503999;
  const std::int64_t d2 = 4611686022722355199;
  EXPECT_EQ((Fix64::from_raw(n2) / Fix64::from_raw(d2)).raw(), ref_div(n2, d2));
  // Every sqrt of a small raw value, and of the values around each power of two.
  for (std::int64_t x = 0; x < 70000; ++x) {
    ASSERT_EQ(sqrt(Fix64::from_raw(x)).raw(), ref_sqrt(x)) << "sqrt " << x;
  }
  for (int p = 1; p < 63; ++p) {
    for (std::int64_t dx = -3; dx <= 3; ++dx) {
      const std::int64_t x = (std::int64_t{1} << p) + dx;
      if (x < 0) continue;
      ASSERT_EQ(sqrt(Fix64::from_raw(x)).raw(), ref_sqrt(x)) << "sqrt " << x;
    }
  }
}

TEST(FixedPoint, OverflowAndInvalidOperationsGiveNaRThatPropagates) {
  const Fix64 big = Fix64::from_double(2.0e9);
  EXPECT_TRUE((big * Fix64(2)).is_nar());
  EXPECT_TRUE((big + big).is_nar());
  EXPECT_TRUE((-big - big).is_nar());
  EXPECT_TRUE((Fix64(1) / Fix64(0)).is_nar());
  EXPECT_TRUE((big / Fix64::from_double(1e-3)).is_nar());
  EXPECT_TRUE(sqrt(Fix64(-1)).is_nar());
  EXPECT_TRUE(Fix64::from_double(std::nan("")).is_nar());
  EXPECT_TRUE(Fix64::from_double(INFINITY).is_nar());
  EXPECT_TRUE(Fix64::from_double(3.0e9).is_nar());
  const Fix64 nar = Fix64::nar();
  EXPECT_TRUE((nar + Fix64(1)).is_nar());
  EXPECT_TRUE((nar * Fix64(0)).is_nar());
  EXPECT_TRUE((-nar).is_nar());
  EXPECT_TRUE(sqrt(nar).is_nar());
  EXPECT_FALSE(dosekit::flight::is_finite(nar));
  EXPECT_TRUE(std::isnan(nar.to_double()));
  // The largest magnitudes stay representable: -INT64_MAX is not NaR.
  EXPECT_FALSE((-Fix64::from_raw(INT64_MAX)).is_nar());
}

TEST(FixedPoint, ResolutionHoldsSiLengthsAndFlowRatesTo1e3) {
  // The reason for Q31.32 over Q16.16: 10 um and 1e-4 m^2/s must be representable to 1e-3.
  for (const double x : {1e-5, 1e-4, 2.3e-5, 3e-3, 0.1, 29.4}) {
    EXPECT_LE(std::fabs(Fix64::from_double(x).to_double() - x) / x, 1e-4) << x;
  }
  EXPECT_NEAR(Fix64::from_raw(1).to_double(), 2.3283064365386963e-10, 1e-25);
}

TEST(FixedPoint, TanAtConfigurationTimeMatchesLibm) {
  using dosekit::flight::tan;
  for (double x = -1.5; x <= 1.5; x += 0.01) {
    const double want = std::tan(x);
    EXPECT_NEAR(tan(Fix64::from_double(x)).to_double(), want, 2e-8 * std::fmax(1.0, want * want))
        << x;
  }
  EXPECT_NEAR(tan(Fix64::from_double(M_PI / 6)).to_double(), 1.0 / std::sqrt(3.0), 1e-9);
  EXPECT_TRUE(tan(Fix64::from_double(1.6)).is_nar());
  EXPECT_TRUE(std::isnan(tan(1.6)));
}
