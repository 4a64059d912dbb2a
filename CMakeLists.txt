# dosekit: granular flow in spacecraft dosing stations under low gravity.
# Parts: flightlib (flight code), ground_dem (DEM simulator), hil_sim (HIL bench), cli.
cmake_minimum_required(VERSION 3.25)
project(dosekit VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# A bare-metal build (toolchain/arm-none-eabi.cmake) has no OS: only flightlib and its
# freestanding test image are built there.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(DOSEKIT_BARE_METAL ON)
else()
  set(DOSEKIT_BARE_METAL OFF)
endif()

option(DOSEKIT_BUILD_TESTS "Build the GoogleTest suites" ON)
option(DOSEKIT_FLIGHT_ONLY "Build flightlib (and its tests) only, e.g. for cross targets" ${DOSEKIT_BARE_METAL})
option(DOSEKIT_BUILD_BENCH "Build the benchmarks in bench/" ON)

# Version string stamped into every output file (sidecars, sweeps).
find_package(Git QUIET)
set(DOSEKIT_GIT_DESCRIBE "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --tags
                  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                  OUTPUT_VARIABLE DOSEKIT_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET)
  if(NOT DOSEKIT_GIT_DESCRIBE)
    set(DOSEKIT_GIT_DESCRIBE "unknown")
  endif()
endif()
set(DOSEKIT_VERSION_STRING "${PROJECT_VERSION}+${DOSEKIT_GIT_DESCRIBE}")

if(DOSEKIT_BUILD_TESTS)
  # Bare metal too: its tests are the semihosted image under qemu-system-arm and size checks.
  enable_testing()
endif()
if(DOSEKIT_BUILD_TESTS AND NOT DOSEKIT_BARE_METAL)
  if(CMAKE_CROSSCOMPILING)
    include(${PROJECT_SOURCE_DIR}/toolchain/googletest-from-source.cmake)
  else()
    find_package(GTest REQUIRED)
  endif()
  include(GoogleTest)
endif()

add_subdirectory(flightlib)

if(NOT DOSEKIT_FLIGHT_ONLY)
  add_subdirectory(ground_dem)
  add_subdirectory(hil_sim)
  add_subdirectory(cli)
  if(DOSEKIT_BUILD_BENCH)
    add_subdirectory(bench)
  endif()
endif()

if(DOSEKIT_BUILD_TESTS)
  add_subdirectory(tests)
endif()

# Installed package: find_package(dosekit) -> dosekit::flight (install rules in flightlib/).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(DOSEKIT_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/dosekit)
install(EXPORT dosekitTargets NAMESPACE dosekit:: DESTINATION ${DOSEKIT_INSTALL_CMAKEDIR} COMPONENT flight)
configure_package_config_file(cmake/dosekitConfig.cmake.in ${PROJECT_BINARY_DIR}/dosekitConfig.cmake
  INSTALL_DESTINATION ${DOSEKIT_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/dosekitConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/dosekitConfig.cmake ${PROJECT_BINARY_DIR}/dosekitConfigVersion.cmake
  DESTINATION ${DOSEKIT_INSTALL_CMAKEDIR} COMPONENT flight)

# format-check / format: clang-format over the project's own sources.
find_program(CLANG_FORMAT_EXE NAMES clang-format clang-format-14)
if(CLANG_FORMAT_EXE AND NOT DOSEKIT_BARE_METAL)
  file(GLOB_RECURSE DOSEKIT_FORMAT_SOURCES CONFIGURE_DEPENDS
       ${CMAKE_CURRENT_SOURCE_DIR}/flightlib/*.[ch]pp ${CMAKE_CURRENT_SOURCE_DIR}/ground_dem/*.[ch]pp
       ${CMAKE_CURRENT_SOURCE_DIR}/hil_sim/*.[ch]pp ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.[ch]pp
       ${CMAKE_CURRENT_SOURCE_DIR}/tests/*.[ch]pp ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.[ch]pp)
  list(FILTER DOSEKIT_FORMAT_SOURCES EXCLUDE REGEX "/generated/")
  add_custom_target(format-check
    COMMAND ${CLANG_FORMAT_EXE} --dry-run --Werror ${DOSEKIT_FORMAT_SOURCES}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} COMMENT "clang-format --dry-run" VERBATIM)
  add_custom_target(format
    COMMAND ${CLANG_FORMAT_EXE} -i ${DOSEKIT_FORMAT_SOURCES}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} COMMENT "clang-format -i" VERBATIM)
endif()
