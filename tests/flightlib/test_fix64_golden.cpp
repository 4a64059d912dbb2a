// The golden vectors (tests/vectors/fix64_golden.hpp, generated on x86-64) on this target:
// x86-64 in the dev tree, aarch64 under qemu-user in the cross tree (the Cortex-M7 image
// tests/baremetal/flight_vectors_image.cpp runs the same check).
#include <gtest/gtest.h>

#include <cstdint>

#include "vectors/fix64_golden.hpp"
#include "vectors/fix64_golden_check.hpp"

TEST(Fix64Golden, EveryValueHasTheHostsRawBits) {
  const dosekit::vectors::GoldenTally t = dosekit::vectors::check_golden();
  EXPECT_EQ(t.failed, 0U) << "first mismatch at value " << t.first_mismatch << " ("
                          << (t.first_label != nullptr ? t.first_label : "") << ")";
  EXPECT_EQ(t.count, sizeof(dosekit::vectors::kFix64Golden) / sizeof(std::int64_t));
  EXPECT_GT(t.passed, 1000U);
}
