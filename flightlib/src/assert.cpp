// Installable assertion handler for DOSEKIT_ASSERT.
#include "dosekit/flight/assert.hpp"

namespace dosekit::flight {
namespace {
AssertHandler g_handler = nullptr;  // written at start-up, before tasks run
}

AssertHandler set_assert_handler(AssertHandler handler) noexcept {
  AssertHandler previous = g_handler;
  g_handler = handler;
  return previous;
}

void assert_failed(const char* expr, const char* file, int line) noexcept {
  if (g_handler != nullptr) {
    g_handler(expr, file, line);
  }
  // A handler that returns (or none) leaves the program here: the system watchdog resets it.
  for (;;) {
  }
}

}  // namespace dosekit::flight
