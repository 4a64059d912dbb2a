# ctest script: regenerates a generated header (tests/vectors/flight_vectors.hpp,
# fix64_golden.hpp) into the build tree and fails if the committed one differs (someone edited
# it by hand or forgot to regenerate).
# Usage: cmake -DGEN=<gen_flight_vectors> -DOUT=<build>/flight_vectors.hpp -DREF=<src header> -P
execute_process(COMMAND ${GEN} ${OUT} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  get_filename_component(gen_name ${GEN} NAME_WE)
  message(FATAL_ERROR "${gen_name} failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT} ${REF} RESULT_VARIABLE diff)
if(NOT diff EQUAL 0)
  get_filename_component(gen_name ${GEN} NAME_WE)
  message(FATAL_ERROR "${REF} is out of date: regenerate it with `${gen_name} ${REF}`")
endif()
