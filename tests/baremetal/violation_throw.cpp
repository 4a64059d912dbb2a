// Deliberate violation (never part of a real image): a library function that throws (compiled
// with -fexceptions). Linked like flightlib into baremetal_violation_throw, whose link must FAIL
// (test baremetal.link_rejects_throw).
int violation_entry(int argc) {
  try {
    if (argc > 100) {
      throw 42;
    }
  } catch (int e) {
    return e;
  }
  return 0;
}
