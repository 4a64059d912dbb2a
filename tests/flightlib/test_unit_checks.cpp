// The freestanding unit checks (tests/vectors/unit_checks.hpp) that the Cortex-M7 image
// (tests/baremetal/unit_checks_image.cpp) also runs: here on x86-64 (dev tree) and aarch64
// (cross-aarch64 tree, under qemu-user).
#include <gtest/gtest.h>

#include "vectors/unit_checks.hpp"

TEST(UnitChecks, EveryFreestandingFlightlibCheckPassesOnThisTarget) {
  unsigned count = 0;
  dosekit::vectors::run_unit_checks([&count](bool ok, const char* what) {
    EXPECT_TRUE(ok) << what;
    ++count;
  });
  EXPECT_GE(count, 110U);  // the list did not lose its checks
}
