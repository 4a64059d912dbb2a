// Bare-metal test image: the freestanding flightlib unit checks (tests/vectors/unit_checks.hpp:
// fixed point, CRC-16, space packets, link frames, flow table, dose estimator, dose controller),
// the same list the host runs in test_unit_checks.cpp. Prints each failing check by name and
// the tally through semihosting; exits non-zero on any failure.
#include "semihosting.hpp"
#include "vectors/unit_checks.hpp"

namespace sh = dosekit::baremetal;

int main() {
  unsigned passed = 0;
  unsigned failed = 0;
  dosekit::vectors::run_unit_checks([&](bool ok, const char* what) {
    if (ok) {
      ++passed;
      return;
    }
    ++failed;
    sh::write("FAILED: ");
    sh::write(what);
    sh::write("\n");
  });
  sh::write("unit checks on cortex-m7: ");
  sh::write_unsigned(passed);
  sh::write(" passed, ");
  sh::write_unsigned(failed);
  sh::write(" failed\n");
  return failed == 0U && passed >= 110U ? 0 : 1;
}
