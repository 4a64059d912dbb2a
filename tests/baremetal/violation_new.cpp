// Deliberate violation (never part of a real image): a library function that uses operator
// new/delete. Linked like flightlib into baremetal_violation_new, whose link must FAIL
// (test baremetal.link_rejects_new).
int violation_entry(int) {
  int* volatile p = new int(3);
  const int v = *p;
  delete p;
  return v - 3;
}
