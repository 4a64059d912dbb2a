# Fails if any of FILES (ELF images or object files, separated by '|') defines or references a
cmake_minimum_required(VERSION 3.25)
# heap or exception-support symbol. Usage:
#   cmake -DNM=<arm-none-eabi-nm> -DFILES=a.elf|b.o -P check_symbols.cmake
# Second line of defence behind the --wrap link rules (those reject references at link time;
# this also catches a heap linked in without a reference through a wrapped name).
if(NOT NM OR NOT FILES)
  message(FATAL_ERROR "check_symbols.cmake: pass -DNM=... -DFILES=...")
endif()
set(forbidden
  "malloc" "free" "calloc" "realloc" "memalign" "aligned_alloc" "posix_memalign"
  "_malloc_r" "_free_r" "_calloc_r" "_realloc_r" "_memalign_r" "_sbrk" "_sbrk_r"
  "__cxa_allocate_exception" "__cxa_free_exception" "__cxa_throw" "__cxa_rethrow"
  "__cxa_begin_catch" "__cxa_end_catch" "__gxx_personality_v0" "_Unwind_Resume"
  "_Unwind_RaiseException")
# operator new / new[] / delete / delete[] in all their overloads (Itanium mangling).
set(forbidden_patterns "^_Znw" "^_Zna" "^_Zdl" "^_Zda")

string(REPLACE "|" ";" files "${FILES}")
set(violations "")
foreach(file IN LISTS files)
  execute_process(COMMAND ${NM} ${file} OUTPUT_VARIABLE listing RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${NM} ${file} failed: ${err}")
  endif()
  string(REPLACE "\n" ";" lines "${listing}")
  foreach(line IN LISTS lines)
    # "address type name" or "         U name"
    if(NOT line MATCHES "([A-Za-z]) ([^ ]+)$")
      continue()
    endif()
    set(type ${CMAKE_MATCH_1})
    set(name ${CMAKE_MATCH_2})
    set(bad FALSE)
    if(name IN_LIST forbidden)
      set(bad TRUE)
    endif()
    foreach(pattern IN LISTS forbidden_patterns)
      if(name MATCHES "${pattern}")
        set(bad TRUE)
      endif()
    endforeach()
    if(bad)
      get_filename_component(base ${file} NAME)
      list(APPEND violations "${base}: ${type} ${name}")
    endif()
  endforeach()
endforeach()
if(violations)
  list(JOIN violations "\n  " text)
  message(FATAL_ERROR "heap or exception symbols found:\n  ${text}")
endif()
list(LENGTH files n)
message(STATUS "no heap or exception symbols in ${n} file(s)")
