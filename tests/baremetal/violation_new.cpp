// Deliberate violation (never part of a real image): operator new/delete. Building
// baremetal_violation_new must FAIL at link time; test baremetal.link_rejects_operator_new.
int main() {
  int* volatile p = new int(3);
  const int v = *p;
  delete p;
  return v - 3;
}
