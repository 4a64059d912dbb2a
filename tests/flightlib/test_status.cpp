// Status values have stable names (they appear in telemetry and CLI output).
#include <gtest/gtest.h>

#include <cstring>

#include "dosekit/flight/status.hpp"

using dosekit::flight::Status;

TEST(Status, EveryStatusHasADistinctName) {
  for (int a = 0; a <= static_cast<int>(Status::overflow); ++a) {
    for (int b = a + 1; b <= static_cast<int>(Status::overflow); ++b) {
      EXPECT_STRNE(to_string(static_cast<Status>(a)), to_string(static_cast<Status>(b)));
    }
    EXPECT_STRNE(to_string(static_cast<Status>(a)), "unknown");
  }
}
