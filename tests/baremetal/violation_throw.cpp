// Deliberate violation (never part of a real image): throws (compiled with -fexceptions).
// Building baremetal_violation_throw must FAIL at link time; test baremetal.link_rejects_exceptions.
int main(int argc, char**) {
  try {
    if (argc > 100) {
      throw 42;
    }
  } catch (int e) {
    return e;
  }
  return 0;
}
