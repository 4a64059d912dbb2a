# Standalone libFuzzer build of the Space Packet decoder and the link-frame decoders (clang
# only; see docs/estimator.md and docs/hil.md; scripts/test runs both briefly when clang-14 and
# its fuzzer runtime are installed):
#   cmake -S fuzz -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14
#   cmake --build build-fuzz && build-fuzz/fuzz_space_packet -max_total_time=60 tests/data/packet_corpus
#   build-fuzz/fuzz_link_frames -max_total_time=60 build-fuzz/link_corpus
# It is its own project so the main tree (GCC) never needs clang; it compiles flightlib's
# codec sources directly with -fsanitize=fuzzer,address,undefined.
cmake_minimum_required(VERSION 3.25)
project(dosekit_fuzz LANGUAGES CXX)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "fuzz/: libFuzzer needs clang (configure with -DCMAKE_CXX_COMPILER=clang++-14)")
endif()
set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(root ${CMAKE_CURRENT_SOURCE_DIR}/..)
add_executable(fuzz_space_packet fuzz_space_packet.cpp
  ${root}/flightlib/src/space_packet.cpp ${root}/flightlib/src/crc16.cpp)
add_executable(fuzz_link_frames fuzz_link_frames.cpp
  ${root}/flightlib/src/link_frames.cpp ${root}/flightlib/src/assert.cpp)
# clang 14 reports __cpp_concepts 201907 (no P0848), so libstdc++ 12 hides std::expected;
# the codec's expected<> types are trivially copyable, for which the rest of <expected>
# compiles under clang 14. Raise the macro for this target only.
foreach(t fuzz_space_packet fuzz_link_frames)
  target_include_directories(${t} PRIVATE ${root}/flightlib/include)
  target_compile_options(${t} PRIVATE -U__cpp_concepts -D__cpp_concepts=202002L
    -Wno-builtin-macro-redefined -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer -g -O1)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
