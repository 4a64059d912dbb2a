# One executable per test_*.cpp; GSL is used here (test side only), never by flightlib.
# Bare metal has no GoogleTest: the shared vectors run in a semihosted image instead.
if(DOSEKIT_BARE_METAL)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/baremetal ${CMAKE_CURRENT_BINARY_DIR}/baremetal)
  return()
endif()
# A cross tree (aarch64) has no GSL for the target: it builds the tests that don't include it.
if(CMAKE_CROSSCOMPILING)
  find_package(GSL QUIET)
else()
  find_package(GSL REQUIRED)
endif()
file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS tests)
  get_filename_component(name ${src} NAME_WE)
  set(libs dosekit::flight)
  if(GSL_FOUND)
    list(APPEND libs GSL::gsl)
  else()
    file(STRINGS ${src} gsl_includes REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]gsl/")
    if(gsl_includes)
      message(STATUS "${name}: needs GSL, not available for ${CMAKE_SYSTEM_PROCESSOR}: host-only")
      continue()
    endif()
  endif()
  dosekit_add_gtest(flight_${name} SOURCES ${src} LIBS ${libs} LABELS flight)
  target_include_directories(flight_${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endforeach()

# Shared test vectors (tests/vectors/): regenerate flight_vectors.hpp into the build tree and
# fail if the committed one differs. Host only: the reference uses the host's long double.
# The no-heap test inspects libdosekit_flight.a with nm, and a probe object that must be flagged.
if(NOT CMAKE_CROSSCOMPILING)
  add_executable(gen_flight_vectors ${PROJECT_SOURCE_DIR}/tests/vectors/gen_flight_vectors.cpp)
  # The reference shares only flightlib's constants (units.hpp), none of its code.
  target_include_directories(gen_flight_vectors PRIVATE ${PROJECT_SOURCE_DIR}/flightlib/include)
  add_test(NAME flight_vectors_up_to_date
    COMMAND ${CMAKE_COMMAND} -DGEN=$<TARGET_FILE:gen_flight_vectors>
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/flight_vectors.hpp
            -DREF=${PROJECT_SOURCE_DIR}/tests/vectors/flight_vectors.hpp
            -P ${PROJECT_SOURCE_DIR}/tests/vectors/check_generated.cmake)
  set_tests_properties(flight_vectors_up_to_date PROPERTIES LABELS flight)
  add_dependencies(dosekit_asan_tests gen_flight_vectors)  # the asan tree runs this test too
  # Golden integer results (Fix64 raw values, codec bytes) of the host, checked on every target.
  add_executable(gen_fix64_golden ${PROJECT_SOURCE_DIR}/tests/vectors/gen_fix64_golden.cpp)
  target_link_libraries(gen_fix64_golden PRIVATE dosekit::flight)
  target_include_directories(gen_fix64_golden PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  add_test(NAME flight_fix64_golden_up_to_date
    COMMAND ${CMAKE_COMMAND} -DGEN=$<TARGET_FILE:gen_fix64_golden>
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/fix64_golden.hpp
            -DREF=${PROJECT_SOURCE_DIR}/tests/vectors/fix64_golden.hpp
            -P ${PROJECT_SOURCE_DIR}/tests/vectors/check_generated.cmake)
  set_tests_properties(flight_fix64_golden_up_to_date PROPERTIES LABELS flight)
  add_dependencies(dosekit_asan_tests gen_fix64_golden)
endif()
# Host and cross (aarch64: the test runs under qemu and calls the cross nm on the cross library).
if(TARGET flight_test_no_heap)
  add_library(dosekit_no_heap_probe OBJECT no_heap_probe.cpp)
  add_dependencies(flight_test_no_heap dosekit_no_heap_probe)
  target_compile_definitions(flight_test_no_heap PRIVATE
    DOSEKIT_NM="${CMAKE_NM}" DOSEKIT_FLIGHT_LIB="$<TARGET_FILE:dosekit_flight>"
    DOSEKIT_NO_HEAP_PROBE="$<TARGET_OBJECTS:dosekit_no_heap_probe>")
endif()

# Installed package: `cmake --install` (component flight) into a scratch prefix, then an
# out-of-tree consumer configured with find_package(dosekit), built and run. Host only; label
# integration (a configure + a build: seconds, and not worth repeating under ASan).
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME flight_install_consumer
    COMMAND ${CMAKE_COMMAND} -DBIN=${PROJECT_BINARY_DIR} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/install_consumer
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install_consumer "-DGENERATOR=${CMAKE_GENERATOR}"
            -DCXX=${CMAKE_CXX_COMPILER} -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/run_consumer.cmake)
  set_tests_properties(flight_install_consumer PROPERTIES LABELS integration TIMEOUT 300)
endif()
