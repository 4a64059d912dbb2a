// Deliberate violation (never part of a real image): calls malloc. Building the image
// baremetal_violation_malloc must FAIL at link time; test baremetal.link_rejects_malloc checks it.
#include <cstdlib>

int main() {
  void* volatile p = std::malloc(16);
  std::free(p);
  return 0;
}
