// Deliberate violation (never part of a real image): a library function that calls malloc.
// Linked like flightlib into baremetal_violation_malloc, whose link must FAIL
// (test baremetal.link_rejects_malloc).
#include <cstdlib>

int violation_entry(int) {
  void* volatile p = std::malloc(16);
  std::free(p);
  return 0;
}
