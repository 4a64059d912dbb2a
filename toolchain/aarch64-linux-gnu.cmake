# 64-bit Arm Linux (flight computers running Linux, e.g. Cortex-A53/A72 boards).
# Binaries run on the build machine under qemu-user through CMAKE_CROSSCOMPILING_EMULATOR,
# so ctest runs the flightlib GoogleTest suite unchanged.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(DOSEKIT_CROSS_TRIPLE aarch64-linux-gnu)
set(DOSEKIT_CROSS_SYSROOT /usr/aarch64-linux-gnu)
include(${CMAKE_CURRENT_LIST_DIR}/gnu-cross-base.cmake)

# No CPU flags: the compiler's default (baseline Armv8-A, no CPU-specific tuning) runs on
# every 64-bit Arm flight computer.
set(CMAKE_FIND_ROOT_PATH ${DOSEKIT_CROSS_SYSROOT})

find_program(DOSEKIT_QEMU_AARCH64 qemu-aarch64 REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR ${DOSEKIT_QEMU_AARCH64} -L ${DOSEKIT_CROSS_SYSROOT})
