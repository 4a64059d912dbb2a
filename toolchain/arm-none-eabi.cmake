# Bare-metal Arm Cortex-M7 with double-precision FPU (FPv5-D16), hard-float ABI, newlib.
# Why this core: the radiation-tolerant MCUs flown on recent rover and lander avionics
# (Microchip SAMRH71 / SAMV71Q21RT) are Cortex-M7 with a double-precision FPU, so double,
# float and Q31.32 fixed point all get exercised on the real instruction set. QEMU models
# the same core as the MPS2-AN500 board, where the test image runs.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR cortex-m7)
set(DOSEKIT_CROSS_TRIPLE arm-none-eabi)
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-base.cmake)

set(DOSEKIT_CPU_FLAGS "-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb")
set(CMAKE_C_FLAGS_INIT "${DOSEKIT_CPU_FLAGS} ${DOSEKIT_BAREMETAL_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${DOSEKIT_CPU_FLAGS} ${DOSEKIT_BAREMETAL_FLAGS} ${DOSEKIT_BAREMETAL_CXX_FLAGS}")
set(CMAKE_ASM_FLAGS_INIT "${DOSEKIT_CPU_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${DOSEKIT_CPU_FLAGS} ${DOSEKIT_BAREMETAL_LINK_FLAGS}")

# The board the test image targets (tests/baremetal/): QEMU's MPS2-AN500 (Cortex-M7 + FPv5-D16).
set(DOSEKIT_QEMU_MACHINE mps2-an500)
set(DOSEKIT_QEMU_CPU cortex-m7)
