# hil_sim: the hardware-in-the-loop bench (plant, sensors, profiles, packet link).
file(GLOB_RECURSE DOSEKIT_HIL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(DOSEKIT_HIL_SOURCES)
  add_library(dosekit_hil STATIC ${DOSEKIT_HIL_SOURCES})
  add_library(dosekit::hil ALIAS dosekit_hil)
  target_include_directories(dosekit_hil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_compile_definitions(dosekit_hil PRIVATE DOSEKIT_VERSION_STRING="${DOSEKIT_VERSION_STRING}")
  target_link_libraries(dosekit_hil PUBLIC dosekit::flight)
endif()
