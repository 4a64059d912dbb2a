# hil_sim: the hardware-in-the-loop bench (plant, sensors, profiles, packet link) and the
# flight side of its link, dosekit-flight.
#
# dosekit-flight links dosekit::flight ONLY: the flight side of the link is built from flight
# code alone (docs/architecture.md). Its resolved link closure is written to dosekit-flight.link.txt at
# generate time, and tests/hil_sim/test_flight_link.cpp checks it (and the binary, with nm).
add_executable(dosekit-flight ${CMAKE_CURRENT_SOURCE_DIR}/flight/main.cpp)
target_link_libraries(dosekit-flight PRIVATE dosekit::flight)
target_compile_options(dosekit-flight PRIVATE -fno-exceptions -fno-rtti)
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/dosekit-flight.link.txt
     CONTENT "$<TARGET_PROPERTY:dosekit-flight,LINK_LIBRARIES>\n")

file(GLOB_RECURSE DOSEKIT_HIL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(DOSEKIT_HIL_SOURCES)
  add_library(dosekit_hil STATIC ${DOSEKIT_HIL_SOURCES})
  add_library(dosekit::hil ALIAS dosekit_hil)
  target_include_directories(dosekit_hil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_compile_definitions(dosekit_hil PRIVATE DOSEKIT_VERSION_STRING="${DOSEKIT_VERSION_STRING}"
    DOSEKIT_HIL_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    DOSEKIT_FLIGHT_EXE_PATH="$<TARGET_FILE:dosekit-flight>" DOSEKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(dosekit_hil PUBLIC dosekit::flight)
  # The bench runs the flight side: building the bench builds it too.
  add_dependencies(dosekit_hil dosekit-flight)
endif()
