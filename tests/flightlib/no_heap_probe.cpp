// A translation unit known to use the heap and exceptions: test_no_heap runs its checker on
// this object too and expects it to be flagged, so the checker cannot pass vacuously.
#include <cstdlib>
#include <stdexcept>

void* dosekit_probe_malloc(unsigned long n) {
  return std::malloc(n);
}
int* dosekit_probe_new() {
  return new int(42);
}
void dosekit_probe_throw() {
  throw std::runtime_error("probe");
}
