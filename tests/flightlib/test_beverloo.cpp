// Beverloo's correlation: a hand-computed circular case, the square (4/pi) and slot (exponent
// 3/2) forms, sqrt(g) scaling, and the domain and input statuses.
#include <gtest/gtest.h>

#include <cmath>

#include "dosekit/flight/beverloo.hpp"
#include "dosekit/flight/fixed_point.hpp"

using namespace dosekit::flight;

namespace {
BeverlooParams<double> params(double g, double D, double d, OrificeShape shape, double L = 0.0) {
  BeverlooParams<double> p;
  p.g_m_s2 = g;
  p.D_m = D;
  p.d_m = d;
  p.shape = shape;
  p.length_m = L;
  return p;
}
const Material<double> kSandstone{2900.0, 0.36};
}  // namespace

TEST(Beverloo, CircularOrificeMatchesHandValue) {
  // D 10 mm, d 1 mm, k 1.5: D - kd = 8.5 mm; rho_b = 2900 * 0.64 = 1856 kg/m^3.
  const double want = 0.58 * 1856 * std::sqrt(9.81) * std::pow(0.0085, 2.5);
  const auto w = beverloo_mass_rate(params(9.81, 0.01, 0.001, OrificeShape::circle), kSandstone);
  ASSERT_TRUE(w);
  EXPECT_NEAR(*w / want, 1.0, 1e-14);
  EXPECT_NEAR(want, 0.0224589, 1e-7);  // 1076.48 * 3.13209 * 6.66112e-6: ~22 g/s
}

TEST(Beverloo, SquareIsFourOverPiTimesCircle) {
  const double c = *beverloo_mass_rate(params(3.71, 0.01, 0.001, OrificeShape::circle), kSandstone);
  const double s = *beverloo_mass_rate(params(3.71, 0.01, 0.001, OrificeShape::square), kSandstone);
  EXPECT_NEAR(s / c, 4 / M_PI, 1e-15);
}

TEST(Beverloo, SlotUsesLengthAndThreeHalvesPower) {
  const double want = 0.58 * 1856 * std::sqrt(1.62) * 0.05 * std::pow(0.0085, 1.5);
  const auto w =
      beverloo_mass_rate(params(1.62, 0.01, 0.001, OrificeShape::slot, 0.05), kSandstone);
  ASSERT_TRUE(w);
  EXPECT_NEAR(*w / want, 1.0, 1e-14);
  EXPECT_EQ(beverloo_mass_rate(params(1.62, 0.01, 0.001, OrificeShape::slot), kSandstone).error(),
            Status::invalid_parameter);  // slot without length
}

TEST(Beverloo, RateScalesWithSqrtGravity) {
  for (const auto shape : {OrificeShape::circle, OrificeShape::square, OrificeShape::slot}) {
    const double w1 = *beverloo_mass_rate(params(1.0, 0.02, 1e-4, shape, 0.1), kSandstone);
    const double w9 = *beverloo_mass_rate(params(9.0, 0.02, 1e-4, shape, 0.1), kSandstone);
    EXPECT_NEAR(w9 / w1, 3.0, 1e-15);
  }
}

TEST(Beverloo, OrificeAtOrBelowTheEmptyAnnulusIsOutOfDomain) {
  EXPECT_EQ(
      beverloo_mass_rate(params(9.81, 0.0015, 0.001, OrificeShape::circle), kSandstone).error(),
      Status::out_of_domain);  // D = k d
  EXPECT_EQ(
      beverloo_mass_rate(params(9.81, 0.001, 0.001, OrificeShape::circle), kSandstone).error(),
      Status::out_of_domain);
  auto p = params(9.81, 0.01, 0.001, OrificeShape::circle);
  p.k = 0.0;  // allowed: no empty annulus
  EXPECT_NEAR(
      *beverloo_mass_rate(p, kSandstone) / (0.58 * 1856 * std::sqrt(9.81) * std::pow(0.01, 2.5)),
      1.0, 1e-14);
}

template <class T>
class BeverlooBadInput : public ::testing::Test {};
using ScalarTypes = ::testing::Types<float, double, Fix64>;
TYPED_TEST_SUITE(BeverlooBadInput, ScalarTypes);

TYPED_TEST(BeverlooBadInput, GivesNamedErrorsNeverNaN) {
  using T = TypeParam;
  const Material<T> m{from_double<T>(2900.0), from_double<T>(0.36)};
  ASSERT_TRUE(beverloo_mass_rate(BeverlooParams<T>{}, m));
  for (const double b : {0.0, -1.0, static_cast<double>(NAN), static_cast<double>(INFINITY)}) {
    for (int field = 0; field < 4; ++field) {
      BeverlooParams<T> p;
      T* fields[] = {&p.g_m_s2, &p.D_m, &p.d_m, &p.C};
      *fields[field] = from_double<T>(b);
      const auto r = beverloo_mass_rate(p, m);
      ASSERT_FALSE(r) << field << " " << b;
      EXPECT_EQ(r.error(), Status::invalid_parameter);
    }
  }
  BeverlooParams<T> p;
  p.k = from_double<T>(-0.5);
  EXPECT_EQ(beverloo_mass_rate(p, m).error(), Status::invalid_parameter);
  EXPECT_EQ(beverloo_mass_rate(BeverlooParams<T>{},
                               Material<T>{from_double<T>(2900.0), from_double<T>(1.0)})
                .error(),
            Status::invalid_parameter);
  EXPECT_EQ(beverloo_mass_rate(BeverlooParams<T>{},
                               Material<T>{from_double<T>(-1.0), from_double<T>(0.3)})
                .error(),
            Status::invalid_parameter);
}
