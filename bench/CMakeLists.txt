# Benchmarks: print figures, assert nothing (tests assert behaviour). See docs/performance.md.
file(GLOB DOSEKIT_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src IN LISTS DOSEKIT_BENCH_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE dosekit::flight)
  foreach(part dosekit::dem dosekit::hil)
    if(TARGET ${part})
      target_link_libraries(${name} PRIVATE ${part})
    endif()
  endforeach()
endforeach()
# Instruction counts per flightlib call under callgrind (bench/callgrind/run).
add_subdirectory(callgrind)
