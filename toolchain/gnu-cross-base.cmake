# Shared part of every dosekit cross toolchain (GNU compilers named <triple>-gcc/-g++).
# A family file sets DOSEKIT_CROSS_TRIPLE (and its CPU/FPU flags), then includes this file.
# CMake reads a toolchain file more than once (and again in every try_compile project), so
# everything here only sets variables and is safe to repeat.
# CPU/FPU flags live only in the family files; warnings live in presets; flight rules
# (-fno-exceptions -fno-rtti ...) live in flightlib/CMakeLists.txt.

if(NOT DOSEKIT_CROSS_TRIPLE)
  message(FATAL_ERROR "gnu-cross-base.cmake: set DOSEKIT_CROSS_TRIPLE before including it")
endif()

find_program(DOSEKIT_CROSS_CXX ${DOSEKIT_CROSS_TRIPLE}-g++ REQUIRED)
find_program(DOSEKIT_CROSS_CC ${DOSEKIT_CROSS_TRIPLE}-gcc REQUIRED)
set(CMAKE_C_COMPILER ${DOSEKIT_CROSS_CC})
set(CMAKE_CXX_COMPILER ${DOSEKIT_CROSS_CXX})
set(CMAKE_ASM_COMPILER ${DOSEKIT_CROSS_CC})
foreach(tool size nm objdump objcopy readelf)
  string(TOUPPER ${tool} TOOL)
  find_program(DOSEKIT_CROSS_${TOOL} ${DOSEKIT_CROSS_TRIPLE}-${tool})
endforeach()

# Libraries and headers come from the target's sysroot only; programs from the host.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# Eigen is header-only and architecture-independent: the host's copy serves every target.
if(NOT DEFINED Eigen3_DIR AND EXISTS /usr/share/eigen3/cmake/Eigen3Config.cmake)
  set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "Eigen3 (header-only) package directory")
endif()
