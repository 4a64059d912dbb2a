cmake_minimum_required(VERSION 3.25)
# Runs COMMAND (a ;-list) and fails unless its exit status is EXPECT_STATUS; echoes its output.
#   cmake "-DCOMMAND=qemu-system-arm;...;image.elf" -DEXPECT_STATUS=0 -P run_expect_status.cmake
execute_process(COMMAND ${COMMAND} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err
                TIMEOUT 100)
message("${out}${err}")
if(NOT "${status}" STREQUAL "${EXPECT_STATUS}")
  message(FATAL_ERROR "exit status ${status}, expected ${EXPECT_STATUS}")
endif()
