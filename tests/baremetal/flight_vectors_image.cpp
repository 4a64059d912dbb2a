// Bare-metal test image: evaluates the shared test vectors (tests/vectors/, the same table the
// host tests use) with flightlib on the target, for every model and every scalar type (float,
// double, Fix64), reports through semihosting and exits non-zero on any mismatch.
// Then the golden integer results (tests/vectors/fix64_golden.hpp: Fix64 arithmetic, every model
// in Fix64, the flow table, the codecs), which must have the host's raw bits exactly.
// Also measures each checker's stack high-water mark by painting the unused stack.
#include <cstdint>

#include "semihosting.hpp"
#include "vectors/fix64_golden_check.hpp"
#include "vectors/vector_check.hpp"

extern "C" std::uint32_t __stack_limit[];  // mps2_an500.ld

namespace sh = dosekit::baremetal;
using dosekit::vectors::VectorTally;

namespace {

constexpr std::uint32_t kPaint = 0x5AA5C33CU;
constexpr std::uintptr_t kRedZoneBytes = 64;  // left unpainted below the caller's SP

std::uintptr_t current_sp() {
  std::uintptr_t sp;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  return sp;
}

// Paints from the stack limit up to just below the current SP; returns that SP.
[[gnu::noinline]] std::uintptr_t paint_stack() {
  const std::uintptr_t sp = current_sp();
  for (volatile std::uint32_t* p = __stack_limit;
       reinterpret_cast<std::uintptr_t>(p) < sp - kRedZoneBytes; ++p) {
    *p = kPaint;
  }
  return sp;
}

// Bytes below `sp` that have been written since paint_stack().
[[gnu::noinline]] unsigned stack_used_below(std::uintptr_t sp) {
  const volatile std::uint32_t* p = __stack_limit;
  while (reinterpret_cast<std::uintptr_t>(p) < sp && *p == kPaint) {
    ++p;
  }
  return static_cast<unsigned>(sp - reinterpret_cast<std::uintptr_t>(p));
}

struct Totals {
  unsigned passed = 0;
  unsigned failed = 0;
};

template <VectorTally (*Check)()>
void run(const char* model, const char* type, Totals& totals) {
  const std::uintptr_t sp = paint_stack();
  const VectorTally t = Check();
  const unsigned stack = stack_used_below(sp);
  totals.passed += t.passed;
  totals.failed += t.failed;
  if (t.passed + t.failed == 0U) {
    ++totals.failed;  // a model without vectors is a broken table, not a pass
    sh::write("no vectors for this model: ");
  }
  sh::write(model);
  sh::write(" <");
  sh::write(type);
  sh::write(">: ");
  sh::write_unsigned(t.passed);
  sh::write(" passed, ");
  sh::write_unsigned(t.failed);
  sh::write(" failed, stack ");
  sh::write_unsigned(stack);
  sh::write(" B\n");
}

template <class T>
void run_type(const char* type, Totals& totals) {
  namespace v = dosekit::vectors;
  run<&v::check_kirya_vectors<T>>("kirya", type, totals);
  run<&v::check_beverloo_vectors<T>>("beverloo", type, totals);
  run<&v::check_dla_vectors<T>>("dla", type, totals);
  run<&v::check_dose_vectors<T>>("dose_time", type, totals);
}

}  // namespace

int main() {
  Totals totals;
  run_type<float>("float", totals);
  run_type<double>("double", totals);
  run_type<dosekit::flight::Fix64>("Fix64", totals);
  {
    const std::uintptr_t sp = paint_stack();
    const dosekit::vectors::GoldenTally g = dosekit::vectors::check_golden();
    const unsigned stack = stack_used_below(sp);
    totals.passed += g.passed;
    totals.failed += g.failed;
    sh::write("golden raw bits (Fix64 models, flow table, estimator, codecs): ");
    sh::write_unsigned(g.passed);
    sh::write(" passed, ");
    sh::write_unsigned(g.failed);
    sh::write(" failed, stack ");
    sh::write_unsigned(stack);
    sh::write(" B\n");
    if (g.failed != 0U) {
      sh::write("first mismatch at value ");
      sh::write_unsigned(static_cast<unsigned>(g.first_mismatch));
      sh::write(": ");
      sh::write(g.first_label);
      sh::write("\n");
    }
  }
  sh::write("flight vectors on cortex-m7: ");
  sh::write_unsigned(totals.passed);
  sh::write(" passed, ");
  sh::write_unsigned(totals.failed);
  sh::write(" failed\n");
  return totals.failed == 0U && totals.passed > 0U ? 0 : 1;
}
