# GoogleTest for a cross build: Debian's libgtest-dev ships the host library plus the sources
# in /usr/src/googletest; a cross tree builds those sources with the cross compiler and gets
# the same GTest::gtest / GTest::gtest_main / GTest::gmock targets that find_package(GTest)
# gives on the host. Included by the top-level CMakeLists.txt when CMAKE_CROSSCOMPILING.
include_guard(GLOBAL)

set(DOSEKIT_GOOGLETEST_SOURCE_DIR /usr/src/googletest CACHE PATH "GoogleTest sources to cross-build")
if(NOT EXISTS ${DOSEKIT_GOOGLETEST_SOURCE_DIR}/CMakeLists.txt)
  message(FATAL_ERROR "Cross build: no GoogleTest sources in ${DOSEKIT_GOOGLETEST_SOURCE_DIR} "
                      "(install libgtest-dev, or set DOSEKIT_GOOGLETEST_SOURCE_DIR)")
endif()

set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
set(BUILD_GMOCK ON CACHE BOOL "" FORCE)
# Only what a test links gets built (EXCLUDE_FROM_ALL); warnings of the third-party code are
# not ours to fix.
add_subdirectory(${DOSEKIT_GOOGLETEST_SOURCE_DIR} ${CMAKE_BINARY_DIR}/_deps/googletest EXCLUDE_FROM_ALL SYSTEM)
foreach(lib gtest gtest_main gmock gmock_main)
  if(TARGET ${lib} AND NOT TARGET GTest::${lib})
    add_library(GTest::${lib} ALIAS ${lib})
  endif()
  if(TARGET ${lib})
    target_compile_options(${lib} PRIVATE -w)
  endif()
endforeach()
set(GTest_FOUND TRUE)
