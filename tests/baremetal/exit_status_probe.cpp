// Proves the exit status of main() reaches ctest through QEMU: returns 7, and the test that
// runs it (baremetal.exit_status_reaches_host) passes only if QEMU exits with exactly 7.
int main() {
  return 7;
}
