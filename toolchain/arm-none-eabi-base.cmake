# Shared part of the bare-metal Arm (arm-none-eabi) toolchains: newlib, no OS, no exceptions.
# A core file (arm-none-eabi.cmake: Cortex-M7) sets the CPU/FPU flags and includes this file.
include(${CMAKE_CURRENT_LIST_DIR}/gnu-cross-base.cmake)

# No OS to run test programs: try_compile() builds static libraries, not executables.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)


set(CMAKE_FIND_ROOT_PATH /usr/lib/${DOSEKIT_CROSS_TRIPLE})

# Dead code goes away at link time (per-function sections + --gc-sections); no exceptions,
# no RTTI anywhere in the image; no thread-safe statics (no OS, no __cxa_guard_* locks).
# Every object also writes its stack frames (-fstack-usage: .su) and its call graph with them
# (-fcallgraph-info=su: .ci), from which tests/baremetal/stack_report.py computes the
# worst-case stack of each flightlib entry point and checks it against a budget.
set(DOSEKIT_BAREMETAL_FLAGS "-ffunction-sections -fdata-sections -fstack-usage -fcallgraph-info=su")
set(DOSEKIT_BAREMETAL_CXX_FLAGS "-fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit")
# newlib + librdimon (Arm semihosting syscalls); the image brings its own start-up code.
set(DOSEKIT_BAREMETAL_LINK_FLAGS "--specs=rdimon.specs -Wl,--gc-sections")

find_program(DOSEKIT_QEMU_SYSTEM_ARM qemu-system-arm)
