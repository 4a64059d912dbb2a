# One executable per test_*.cpp; GSL is used here (test side only), never by flightlib.
find_package(GSL REQUIRED)
file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS tests)
  get_filename_component(name ${src} NAME_WE)
  dosekit_add_gtest(flight_${name} SOURCES ${src} LIBS dosekit::flight GSL::gsl LABELS flight)
  target_include_directories(flight_${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endforeach()
