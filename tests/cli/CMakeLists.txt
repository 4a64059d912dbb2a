# CLI tests: unit tests of the option/JSON helpers, and end-to-end runs of the dosekit
find_package(nlohmann_json 3 REQUIRED)
# executable (DOSEKIT_EXE) that check the contract: JSON fields, exit code 2 on bad input.
file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS tests)
  get_filename_component(name ${src} NAME_WE)
  dosekit_add_gtest(cli_${name} SOURCES ${src} LIBS dosekit_cli_core nlohmann_json::nlohmann_json LABELS cli)
  target_include_directories(cli_${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(cli_${name} PRIVATE DOSEKIT_EXE="$<TARGET_FILE:dosekit>")
  add_dependencies(cli_${name} dosekit)
endforeach()
