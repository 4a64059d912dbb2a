# The `dosekit` executable: one contract for every command (docs/architecture.md, "The CLI contract").
# Each command is a src/cmd_*.cpp that registers itself; adding a command adds a file.
# Everything else in src/ (option helpers over CLI11, JSON output over nlohmann-json, CSV
# helpers) forms dosekit_cli_core, which the CLI tests link directly.
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
file(GLOB DOSEKIT_CLI_ALL CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
file(GLOB DOSEKIT_CLI_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cmd_*.cpp)
set(DOSEKIT_CLI_CORE ${DOSEKIT_CLI_ALL})
list(REMOVE_ITEM DOSEKIT_CLI_CORE ${DOSEKIT_CLI_COMMANDS} ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)

add_library(dosekit_cli_core STATIC ${DOSEKIT_CLI_CORE})
target_include_directories(dosekit_cli_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dosekit_cli_core PUBLIC dosekit::flight CLI11::CLI11 nlohmann_json::nlohmann_json)
foreach(part dosekit::dem dosekit::hil)
  if(TARGET ${part})
    target_link_libraries(dosekit_cli_core PUBLIC ${part})
  endif()
endforeach()

add_executable(dosekit ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp ${DOSEKIT_CLI_COMMANDS})
target_compile_definitions(dosekit PRIVATE DOSEKIT_VERSION_STRING="${DOSEKIT_VERSION_STRING}")
target_link_libraries(dosekit PRIVATE dosekit_cli_core dosekit::flight)
foreach(part dosekit::dem dosekit::hil)
  if(TARGET ${part})
    target_link_libraries(dosekit PRIVATE ${part})
  endif()
endforeach()
# GCC 12 reports a false -Wnull-dereference inside CLI11's split() (std::string moves inlined
# into main's CLI::App construction); nothing of ours is involved.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp PROPERTIES COMPILE_OPTIONS
                            -Wno-null-dereference)
