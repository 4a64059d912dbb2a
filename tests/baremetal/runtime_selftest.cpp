// Self-test of the image runtime itself (start-up code, semihosting, integer formatting), so a
// broken runtime cannot masquerade as passing vectors: .data was copied from flash, .bss was
// zeroed, constructors ran, the double-precision FPU executes, and numbers print correctly.
// Prints "N passed, N failed" and exits non-zero on any failure.
#include <cstdint>
#include <cstring>

#include "semihosting.hpp"

namespace sh = dosekit::baremetal;

namespace {

unsigned g_passed = 0;
unsigned g_failed = 0;

void check(bool ok, const char* what) {
  if (ok) {
    ++g_passed;
  } else {
    ++g_failed;
    sh::write("FAILED: ");
    sh::write(what);
    sh::write("\n");
  }
}

// Lives in .data (non-zero initialiser): only correct if Reset_Handler copied it from flash.
volatile std::uint32_t g_data_word = 0xC0FFEE42U;
// Lives in .bss: only zero if Reset_Handler cleared it (RAM starts with garbage on hardware).
volatile std::uint32_t g_bss_words[4];

struct RunsAtStartUp {
  RunsAtStartUp() { value = 1234; }
  int value = 0;
};
RunsAtStartUp g_constructed;  // dynamic initialisation through .init_array

bool formats(std::uint64_t value, const char* expected) {
  char buffer[21];
  const unsigned n = sh::format_unsigned(value, buffer);
  return n == std::strlen(expected) && std::strcmp(buffer, expected) == 0;
}

}  // namespace

int main() {
  check(g_data_word == 0xC0FFEE42U, ".data copied from flash");
  check(g_bss_words[0] == 0U && g_bss_words[3] == 0U, ".bss zeroed");
  check(g_constructed.value == 1234, "static constructors ran");

  check(formats(0U, "0"), "format 0");
  check(formats(7U, "7"), "format 7");
  check(formats(1000U, "1000"), "format 1000");
  check(formats(4294967296ULL, "4294967296"), "format 2^32");
  check(formats(18446744073709551615ULL, "18446744073709551615"), "format 2^64-1");

  // Double precision in hardware (FPv5-D16): 1 + 2^-40 is exact in double, lost in float;
  // sqrt is correctly rounded (IEEE 754), so sqrt(2) is exactly the double 0x1.6a09e667f3bcdp+0.
  volatile double one = 1.0;
  volatile double tiny = 1.0 / 1099511627776.0;  // 2^-40
  check((one + tiny) - one == tiny, "double keeps 2^-40");
  volatile double two = 2.0;
  const double root = __builtin_sqrt(two);
  check(root == 0x1.6a09e667f3bcdp+0, "sqrt(2) correctly rounded in double");

  sh::write("runtime self-test: ");
  sh::write_unsigned(g_passed);
  sh::write(" passed, ");
  sh::write_unsigned(g_failed);
  sh::write(" failed\n");
  return g_failed == 0U ? 0 : 1;
}
