// Start-up code of the bare-metal test image (Cortex-M7 on QEMU MPS2-AN500): the vector table,
// Reset_Handler (FPU on, .data copied, .bss zeroed, constructors run, main(), exit status over
// semihosting) and fault handlers that report and exit non-zero instead of hanging CI.
// newlib's crt0 is not used (-nostartfiles): its initialise_monitor_handles() sets up stdio,
// which links _malloc_r, and the image must stay heap-free.
#include <cstdint>

#include "semihosting.hpp"

extern "C" {
// From mps2_an500.ld.
extern std::uint32_t __data_start[];
extern std::uint32_t __data_end[];
extern const std::uint32_t __data_load[];
extern std::uint32_t __bss_start[];
extern std::uint32_t __bss_end[];
extern std::uint32_t __stack_top[];
using InitFunction = void (*)();
extern InitFunction __preinit_array_start[];
extern InitFunction __preinit_array_end[];
extern InitFunction __init_array_start[];
extern InitFunction __init_array_end[];

int main();
[[noreturn]] void Reset_Handler();
}

namespace {

namespace sh = dosekit::baremetal;

// Coprocessor Access Control Register (Armv7-M ARM, B3.2.20): CP10 and CP11 full access.
volatile std::uint32_t* const kCpacr = reinterpret_cast<volatile std::uint32_t*>(0xE000ED88U);

[[gnu::noinline]] void enable_fpu() {
  *kCpacr = *kCpacr | (0xFU << 20);
  __asm__ volatile("dsb\n\tisb" ::: "memory");
}

// Word loops over volatile pointers: the compiler may not turn them into memcpy/memset calls
// (nothing of libc runs before .data and .bss are in place).
void copy_data() {
  volatile std::uint32_t* dst = __data_start;
  const volatile std::uint32_t* src = __data_load;
  while (dst < __data_end) {
    *dst++ = *src++;
  }
}

void zero_bss() {
  for (volatile std::uint32_t* p = __bss_start; p < __bss_end; ++p) {
    *p = 0U;
  }
}

void run_constructors() {
  for (InitFunction* f = __preinit_array_start; f < __preinit_array_end; ++f) {
    (*f)();
  }
  for (InitFunction* f = __init_array_start; f < __init_array_end; ++f) {
    (*f)();
  }
}

[[noreturn]] void report_fault(const char* name) {
  std::uint32_t cfsr = *reinterpret_cast<volatile std::uint32_t*>(0xE000ED28U);
  sh::write("FAULT: ");
  sh::write(name);
  sh::write(" CFSR=");
  sh::write_hex(cfsr);
  sh::write("\n");
  sh::exit(3);
}

extern "C" [[noreturn]] void NMI_Handler() {
  report_fault("NMI");
}
extern "C" [[noreturn]] void HardFault_Handler() {
  report_fault("HardFault");
}
extern "C" [[noreturn]] void MemManage_Handler() {
  report_fault("MemManage");
}
extern "C" [[noreturn]] void BusFault_Handler() {
  report_fault("BusFault");
}
extern "C" [[noreturn]] void UsageFault_Handler() {
  report_fault("UsageFault");
}
extern "C" [[noreturn]] void Unexpected_Handler() {
  report_fault("unexpected interrupt");
}

using Vector = void (*)();

}  // namespace

extern "C" void Reset_Handler() {
  enable_fpu();  // before any floating-point instruction
  copy_data();
  zero_bss();
  run_constructors();
  sh::exit(main());
}

// abort() (e.g. from a failed libc assert) ends the run with a message and status 134, like a
// hosted SIGABRT. Defining it here keeps newlib's abort -> raise -> _kill chain (and with it
// the rdimon stdio set-up that links malloc) out of the image.
extern "C" [[noreturn]] void abort() {
  sh::write("abort() called\n");
  sh::exit(134);
}

// Armv7-M vector table: initial MSP, then the exception handlers (16 entries, no IRQs used).
[[gnu::section(".vectors"), gnu::used]] const Vector kVectorTable[16] = {
    reinterpret_cast<Vector>(__stack_top),
    Reset_Handler,
    NMI_Handler,
    HardFault_Handler,
    MemManage_Handler,
    BusFault_Handler,
    UsageFault_Handler,
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    Unexpected_Handler,  // SVCall
    Unexpected_Handler,  // DebugMonitor
    nullptr,
    Unexpected_Handler,  // PendSV
    Unexpected_Handler,  // SysTick
};
