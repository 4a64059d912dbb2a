# Bare-metal tests (cross-arm-none-eabi preset): images for QEMU's MPS2-AN500 (Cortex-M7,
# FPv5-D16) run with semihosting; each prints "N passed, N failed" and its exit status is the
# verdict. Also: the heap/exception link rules and their proof, and the stack budgets.
# Added by tests/flightlib/CMakeLists.txt when DOSEKIT_BARE_METAL.
if(NOT CMAKE_CXX_FLAGS MATCHES "-mcpu=cortex-m7")
  # A -DCMAKE_CXX_FLAGS=... on the command line replaces the toolchain's CMAKE_CXX_FLAGS_INIT.
  message(FATAL_ERROR "tests/baremetal: CMAKE_CXX_FLAGS lost the toolchain's CPU flags "
                      "('${CMAKE_CXX_FLAGS}'); configure with toolchain/arm-none-eabi.cmake "
                      "and without overriding CMAKE_CXX_FLAGS")
endif()
if(NOT DOSEKIT_QEMU_SYSTEM_ARM)
  message(FATAL_ERROR "tests/baremetal: qemu-system-arm not found (Debian package qemu-system-arm)")
endif()

set(DOSEKIT_QEMU_COMMAND ${DOSEKIT_QEMU_SYSTEM_ARM} -M ${DOSEKIT_QEMU_MACHINE} -cpu ${DOSEKIT_QEMU_CPU}
    -nographic -monitor none -semihosting-config enable=on,target=native -kernel)

# Start-up code + semihosting, shared by every image.
add_library(dosekit_baremetal_runtime STATIC startup.cpp semihosting.cpp)
target_compile_options(dosekit_baremetal_runtime PRIVATE -Wall -Wextra -Wconversion -Werror)

# Every allocator and every piece of exception support is wrapped to a symbol nobody defines:
# a reference from anywhere in the image (flightlib, libstdc++, newlib) fails the link with
# "undefined reference to `__wrap_<name>'". Sized for ILP32 (size_t = unsigned int: 'j').
set(DOSEKIT_BAREMETAL_FORBIDDEN
  malloc free calloc realloc memalign aligned_alloc posix_memalign
  _malloc_r _free_r _calloc_r _realloc_r _memalign_r _sbrk _sbrk_r
  _Znwj _Znaj _ZnwjRKSt9nothrow_t _ZnajRKSt9nothrow_t _ZnwjSt11align_val_t _ZnajSt11align_val_t
  _ZdlPv _ZdaPv _ZdlPvj _ZdaPvj _ZdlPvSt11align_val_t _ZdaPvSt11align_val_t
  _ZdlPvjSt11align_val_t _ZdaPvjSt11align_val_t
  __cxa_allocate_exception __cxa_free_exception __cxa_throw __cxa_rethrow
  __cxa_begin_catch __cxa_end_catch __gxx_personality_v0 _Unwind_Resume _Unwind_RaiseException)
list(TRANSFORM DOSEKIT_BAREMETAL_FORBIDDEN PREPEND "-Wl,--wrap=" OUTPUT_VARIABLE DOSEKIT_BAREMETAL_WRAPS)

set(DOSEKIT_BAREMETAL_LDSCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld)

# dosekit_add_baremetal_image(NAME SOURCES files... [LIBS targets...] [EXCLUDE_FROM_ALL])
function(dosekit_add_baremetal_image name)
  cmake_parse_arguments(ARG "EXCLUDE_FROM_ALL" "" "SOURCES;LIBS" ${ARGN})
  if(ARG_EXCLUDE_FROM_ALL)
    add_executable(${name} EXCLUDE_FROM_ALL ${ARG_SOURCES})
  else()
    add_executable(${name} ${ARG_SOURCES})
  endif()
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${DOSEKIT_BAREMETAL_LDSCRIPT})
  target_link_libraries(${name} PRIVATE dosekit_baremetal_runtime ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_link_options(${name} PRIVATE -nostartfiles -T${DOSEKIT_BAREMETAL_LDSCRIPT}
    -Wl,-Map=$<TARGET_FILE_DIR:${name}>/${name}.map ${DOSEKIT_BAREMETAL_WRAPS})
endfunction()

# dosekit_add_qemu_test(NAME IMAGE target [EXPECT_STATUS n])
function(dosekit_add_qemu_test name)
  cmake_parse_arguments(ARG "" "IMAGE;EXPECT_STATUS" "" ${ARGN})
  if(NOT DEFINED ARG_EXPECT_STATUS)
    set(ARG_EXPECT_STATUS 0)
  endif()
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -DEXPECT_STATUS=${ARG_EXPECT_STATUS}
    "-DCOMMAND=${DOSEKIT_QEMU_COMMAND};$<TARGET_FILE:${ARG_IMAGE}>"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_expect_status.cmake)
  set_tests_properties(${name} PROPERTIES LABELS "flight;baremetal" TIMEOUT 120)
endfunction()

# 1. The runtime itself, and that an exit status reaches ctest.
dosekit_add_baremetal_image(baremetal_runtime_selftest SOURCES runtime_selftest.cpp)
dosekit_add_qemu_test(baremetal.runtime_selftest IMAGE baremetal_runtime_selftest)
dosekit_add_baremetal_image(baremetal_exit_status_probe SOURCES exit_status_probe.cpp)
dosekit_add_qemu_test(baremetal.exit_status_reaches_host IMAGE baremetal_exit_status_probe EXPECT_STATUS 7)

# 2. Proof that the link rules bite: each deliberately violating image must fail to link,
#    naming the wrapped symbol. (Built on demand by the test; one ninja at a time.)
#    The violation sits in a static library, linked into the image the way flightlib is.
foreach(kind malloc new throw)
  add_library(dosekit_violation_${kind} STATIC EXCLUDE_FROM_ALL violation_${kind}.cpp)
  dosekit_add_baremetal_image(baremetal_violation_${kind} SOURCES violation_main.cpp
    LIBS dosekit_violation_${kind} EXCLUDE_FROM_ALL)
endforeach()
target_compile_options(dosekit_violation_throw PRIVATE -fexceptions)
set(DOSEKIT_VIOLATION_malloc "__wrap_malloc")
set(DOSEKIT_VIOLATION_new "__wrap__Znwj")
set(DOSEKIT_VIOLATION_throw "__wrap___cxa_allocate_exception")
foreach(kind malloc new throw)
  add_test(NAME baremetal.link_rejects_${kind}
    COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target baremetal_violation_${kind})
  set_tests_properties(baremetal.link_rejects_${kind} PROPERTIES LABELS "flight;baremetal"
    PASS_REGULAR_EXPRESSION "undefined reference to `${DOSEKIT_VIOLATION_${kind}}'"
    RESOURCE_LOCK dosekit_cross_build TIMEOUT 120)
endforeach()

# 3. The symbol check (second line of defence) passes on clean images and catches a violation:
#    the violating sources as plain objects must be rejected.
add_library(dosekit_baremetal_violation_objects OBJECT violation_malloc.cpp violation_new.cpp violation_throw.cpp)
set_source_files_properties(violation_throw.cpp TARGET_DIRECTORY dosekit_baremetal_violation_objects
  PROPERTIES COMPILE_OPTIONS -fexceptions)
add_test(NAME baremetal.symbol_check_catches_violations
  COMMAND ${CMAKE_COMMAND} -DNM=${DOSEKIT_CROSS_NM}
    "-DFILES=$<JOIN:$<TARGET_OBJECTS:dosekit_baremetal_violation_objects>,|>"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_symbols.cmake)
set_tests_properties(baremetal.symbol_check_catches_violations PROPERTIES LABELS "flight;baremetal"
  PASS_REGULAR_EXPRESSION "violation_malloc.cpp.obj: U malloc.*violation_new.cpp.obj: U _Znwj.*violation_throw.cpp.obj: U __cxa_throw")

set(DOSEKIT_BAREMETAL_CLEAN_IMAGES baremetal_runtime_selftest)

# 4. The shared test vectors (tests/vectors/, generated by the models engineer) for every model
#    and every scalar type, on the target.
dosekit_add_baremetal_image(baremetal_flight_vectors SOURCES flight_vectors_image.cpp LIBS dosekit::flight)
dosekit_add_qemu_test(baremetal.flight_vectors IMAGE baremetal_flight_vectors)
list(APPEND DOSEKIT_BAREMETAL_CLEAN_IMAGES baremetal_flight_vectors)
#    The freestanding unit checks of every flightlib module (tests/vectors/unit_checks.hpp), the
#    list the host runs in tests/flightlib/test_unit_checks.cpp.
dosekit_add_baremetal_image(baremetal_unit_checks SOURCES unit_checks_image.cpp LIBS dosekit::flight)
dosekit_add_qemu_test(baremetal.unit_checks IMAGE baremetal_unit_checks)
list(APPEND DOSEKIT_BAREMETAL_CLEAN_IMAGES baremetal_unit_checks)


# 5. Footprint of each model per scalar type: one image per (model, type) and a baseline per
#    type; footprint_report.py prints the differences and checks footprint_budgets.txt.
set(footprint_images "")
set(footprint_type_ids 1 2 3)
set(footprint_types float double Fix64)
set(footprint_model_ids 0 1 2 3 4 5)
set(footprint_models baseline kirya beverloo dla dose_time dose_estimator)
foreach(type_id type IN ZIP_LISTS footprint_type_ids footprint_types)
  foreach(model_id model IN ZIP_LISTS footprint_model_ids footprint_models)
    if(model STREQUAL "dose_estimator" AND type STREQUAL "Fix64")
      continue()  # the estimator is instantiated for float and double only
    endif()
    set(image baremetal_footprint_${model}_${type})
    dosekit_add_baremetal_image(${image} SOURCES footprint_image.cpp LIBS dosekit::flight)
    target_compile_definitions(${image} PRIVATE DOSEKIT_FOOTPRINT_MODEL=${model_id}
      DOSEKIT_FOOTPRINT_TYPE=${type_id})
    list(APPEND footprint_images ${image})
    list(APPEND DOSEKIT_BAREMETAL_CLEAN_IMAGES ${image})
  endforeach()
endforeach()
add_custom_target(dosekit_footprint_images DEPENDS ${footprint_images})
add_test(NAME baremetal.footprint_budgets
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/footprint_report.py
    --dir ${CMAKE_CURRENT_BINARY_DIR} --budgets ${CMAKE_CURRENT_SOURCE_DIR}/footprint_budgets.txt)
set_tests_properties(baremetal.footprint_budgets PROPERTIES LABELS "flight;baremetal")

# 6. Worst-case stack of every flightlib global function (from the .ci call graphs written by
#    -fcallgraph-info=su, see toolchain/arm-none-eabi-base.cmake) against stack_budgets.txt,
#    and proof that an over-budget function fails the check.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
#    Frames of the libm/newlib functions flightlib calls come from the disassembly of images that
#    call every model and the estimator (section 4 and 6 images).
set(DOSEKIT_STACK_REPORT ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/stack_report.py
    --ci-dir $<TARGET_FILE_DIR:dosekit_flight>/CMakeFiles/dosekit_flight.dir
    --nm ${DOSEKIT_CROSS_NM} --lib $<TARGET_FILE:dosekit_flight>
    --elf $<TARGET_FILE:baremetal_flight_vectors>
    --elf $<TARGET_FILE:baremetal_footprint_dose_estimator_float>
    --elf $<TARGET_FILE:baremetal_footprint_dose_estimator_double>
    --elf $<TARGET_FILE:dosekit-flight-m7>)
add_test(NAME baremetal.stack_budgets
  COMMAND ${DOSEKIT_STACK_REPORT} --budgets ${CMAKE_CURRENT_SOURCE_DIR}/stack_budgets.txt)
add_test(NAME baremetal.stack_check_catches_over_budget
  COMMAND ${DOSEKIT_STACK_REPORT} --budgets ${CMAKE_CURRENT_SOURCE_DIR}/stack_budgets_probe.txt)
set_tests_properties(baremetal.stack_budgets baremetal.stack_check_catches_over_budget
  PROPERTIES LABELS "flight;baremetal")
set_tests_properties(baremetal.stack_check_catches_over_budget PROPERTIES
  PASS_REGULAR_EXPRESSION "OVER .* entry points, [1-9][0-9]* over budget or unbounded")

# 8. Worst-case instructions per call of every per-tick entry point (m7_worst_case_image.cpp,
#    counted under QEMU -icount) against instruction_budgets.txt, and proof that an over-budget
#    entry fails the check.
dosekit_add_baremetal_image(baremetal_m7_worst_case SOURCES m7_worst_case_image.cpp LIBS dosekit::flight)
list(APPEND DOSEKIT_BAREMETAL_CLEAN_IMAGES baremetal_m7_worst_case)
set(DOSEKIT_QEMU_BASE ${DOSEKIT_QEMU_SYSTEM_ARM} -M ${DOSEKIT_QEMU_MACHINE} -cpu ${DOSEKIT_QEMU_CPU}
    -nographic -monitor none -semihosting-config enable=on,target=native)
foreach(kind budgets check_catches_over_budget)
  set(file instruction_budgets.txt)
  if(kind STREQUAL "check_catches_over_budget")
    set(file instruction_budgets_probe.txt)
  endif()
  add_test(NAME baremetal.instruction_${kind}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/instruction_report.py
      "--qemu=${DOSEKIT_QEMU_BASE}" --image $<TARGET_FILE:baremetal_m7_worst_case>
      --budgets ${CMAKE_CURRENT_SOURCE_DIR}/${file})
  set_tests_properties(baremetal.instruction_${kind} PROPERTIES LABELS "flight;baremetal" TIMEOUT 300)
endforeach()
set_tests_properties(baremetal.instruction_check_catches_over_budget PROPERTIES
  PASS_REGULAR_EXPRESSION "\\| OVER \\|.* [1-9][0-9]* over budget")

# 9. The flight side of the HIL bench as a Cortex-M7 image (processor in the loop): flightlib's
#    FlightLoop on the CMSDK UART, run by `dosekit hil replay --flight-target cortex-m7`.
dosekit_add_baremetal_image(dosekit-flight-m7 SOURCES ${PROJECT_SOURCE_DIR}/hil_sim/flight/m7_main.cpp
  LIBS dosekit::flight)
target_compile_options(dosekit-flight-m7 PRIVATE -Wall -Wextra -Wconversion -Werror
  -ffp-contract=off)  # as flightlib (flightlib/CMakeLists.txt): host and image round alike
list(APPEND DOSEKIT_BAREMETAL_CLEAN_IMAGES dosekit-flight-m7)

#    One short profile through the bench against the image (and against the host process, for
#    bit-identity). The bench is a host program: the dev preset's dosekit (DOSEKIT_HOST_CLI).
#    Skipped (exit 77) without qemu-system-arm or that executable.
set(DOSEKIT_HOST_CLI "${PROJECT_SOURCE_DIR}/build/dev/cli/dosekit" CACHE FILEPATH
    "host dosekit executable that runs the processor-in-the-loop replay")
add_test(NAME baremetal.pil_replay_short_profile
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_pil_replay.py
    --dosekit ${DOSEKIT_HOST_CLI} --qemu ${DOSEKIT_QEMU_SYSTEM_ARM}
    --image $<TARGET_FILE:dosekit-flight-m7>
    --profile ${PROJECT_SOURCE_DIR}/tests/data/pil/mars-hop-12s.csv
    --out ${CMAKE_CURRENT_BINARY_DIR}/pil_replay)
set_tests_properties(baremetal.pil_replay_short_profile PROPERTIES LABELS "flight;baremetal;hil"
  SKIP_RETURN_CODE 77 TIMEOUT 300)

# 7. No image that links flightlib holds a heap or exception symbol (checked on the final ELFs).
set(clean_files "")
foreach(image IN LISTS DOSEKIT_BAREMETAL_CLEAN_IMAGES)
  list(APPEND clean_files "$<TARGET_FILE:${image}>")
endforeach()
add_test(NAME baremetal.images_have_no_heap_or_exception_symbols
  COMMAND ${CMAKE_COMMAND} -DNM=${DOSEKIT_CROSS_NM} "-DFILES=$<JOIN:${clean_files},|>"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_symbols.cmake)
set_tests_properties(baremetal.images_have_no_heap_or_exception_symbols PROPERTIES LABELS "flight;baremetal")

# Benchmark image (not a test): Cortex-M7 instructions per call under QEMU -icount, run by
# bench/callgrind/run-cortex-m7.
dosekit_add_baremetal_image(baremetal_m7_instructions SOURCES m7_instructions_image.cpp LIBS dosekit::flight)
list(APPEND DOSEKIT_BAREMETAL_CLEAN_IMAGES baremetal_m7_instructions)
