// The shared test vectors (tests/vectors/flight_vectors.hpp) pass on the host for every scalar
// type; the cross-target images run the same check_all_vectors<T>().
#include <gtest/gtest.h>

#include "dosekit/flight/fixed_point.hpp"
#include "dosekit/flight/units.hpp"
#include "vectors/vector_check.hpp"

using dosekit::flight::Fix64;
using dosekit::flight::kG0;
using namespace dosekit::vectors;

namespace {
template <class T>
void expect_all_pass(const char* type) {
  const VectorTally kirya = check_kirya_vectors<T>();
  const VectorTally bev = check_beverloo_vectors<T>();
  const VectorTally dla = check_dla_vectors<T>();
  const VectorTally dose = check_dose_vectors<T>();
  EXPECT_EQ(kirya.failed, 0u) << type << " kirya";
  EXPECT_EQ(bev.failed, 0u) << type << " beverloo";
  EXPECT_EQ(dla.failed, 0u) << type << " dla";
  EXPECT_EQ(dose.failed, 0u) << type << " dose";
  const VectorTally all = check_all_vectors<T>();
  EXPECT_EQ(all.failed, 0u) << type;
  EXPECT_EQ(all.passed, std::size(kKiryaVectors) + std::size(kBeverlooVectors) +
                            std::size(kDlaVectors) + std::size(kDoseVectors))
      << type;
}
}  // namespace

TEST(Vectors, AllPassForDouble) {
  expect_all_pass<double>("double");
}
TEST(Vectors, AllPassForFloat) {
  expect_all_pass<float>("float");
}
TEST(Vectors, AllPassForFix64) {
  expect_all_pass<Fix64>("Fix64");
}

TEST(Vectors, CheckerFlagsAWrongExpectation) {
  // The checker is not vacuous: a tolerance of zero for double makes the Kirya vectors fail
  // unless every result is bit-exact, and a shifted expectation fails at any tolerance.
  EXPECT_FALSE(detail::near(1.0, 1.0 + 1e-9, 1.0, 1e-12));
  EXPECT_TRUE(detail::near(1.0, 1.0 + 1e-13, 1.0, 1e-12));
  EXPECT_FALSE(detail::near(__builtin_nan(""), 1.0, 1.0, 1.0));
}

TEST(Vectors, SpanTheEnvelope) {
  double g_lo = 1e9, g_hi = 0, mu_lo = 1e9, mu_hi = 0, a_lo = 1e9, a_hi = 0, d_lo = 1e9, d_hi = 0;
  for (const KiryaVector& v : kKiryaVectors) {
    g_lo = std::min(g_lo, v.g_m_s2), g_hi = std::max(g_hi, v.g_m_s2);
    mu_lo = std::min(mu_lo, v.mu), mu_hi = std::max(mu_hi, v.mu);
    a_lo = std::min(a_lo, v.a_m), a_hi = std::max(a_hi, v.a_m);
    d_lo = std::min(d_lo, v.d_m), d_hi = std::max(d_hi, v.d_m);
  }
  EXPECT_LE(g_lo, 0.05 * kG0 * 1.001);
  EXPECT_GE(g_hi, 3 * kG0 * 0.999);
  EXPECT_LE(mu_lo, 0.05);
  EXPECT_GE(mu_hi, 1.2);
  EXPECT_LE(a_lo, 0.002);
  EXPECT_GE(a_hi, 0.1);
  EXPECT_LE(d_lo, 1e-5);
  EXPECT_GE(d_hi, 0.003);
  int exited = 0, unreachable = 0;
  for (const DlaVector& v : kDlaVectors) {
    exited += v.status == 3 ? 1 : 0;
    unreachable += v.empty_status == 2 ? 1 : 0;
  }
  EXPECT_GE(exited, 1);
  EXPECT_GE(unreachable, 1);
}
