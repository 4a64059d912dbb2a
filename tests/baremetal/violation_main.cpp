// main() of the deliberately violating images: calls the violation, which lives in a static
// library linked exactly like flightlib (see baremetal_violation_* in CMakeLists.txt).
int violation_entry(int argc);

int main() {
  return violation_entry(1);
}
