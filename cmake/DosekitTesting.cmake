# dosekit_add_gtest(NAME SOURCES files... LIBS targets... LABELS labels...)
# One GoogleTest executable per test file keeps parts independent. Tests labelled
# "flight" or "cli" are also collected into the `dosekit_asan_tests` target, which
# scripts/test builds under the asan preset.
include_guard(GLOBAL)
if(NOT TARGET dosekit_asan_tests)
  add_custom_target(dosekit_asan_tests)
endif()

function(dosekit_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    DOSEKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DOSEKIT_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS "${ARG_LABELS}" DISCOVERY_TIMEOUT 60)
  foreach(label IN LISTS ARG_LABELS)
    if(label STREQUAL "flight" OR label STREQUAL "cli")
      add_dependencies(dosekit_asan_tests ${name})
    endif()
  endforeach()
endfunction()
