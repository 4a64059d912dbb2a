# flightlib: the flight code. No heap, no exceptions, no RTTI (docs/architecture.md, "flightlib's rules").
# The models are templates in include/; src/ holds the explicit instantiations for the three
# scalar types (float, double, Fix64), so a flight build links ordinary object code and the
# no-heap check (tests/flightlib/test_no_heap) can inspect it with nm.
file(GLOB DOSEKIT_FLIGHT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dosekit_flight STATIC ${DOSEKIT_FLIGHT_SOURCES})
add_library(dosekit::flight ALIAS dosekit_flight)
target_include_directories(dosekit_flight PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_compile_features(dosekit_flight PUBLIC cxx_std_23)

# Eigen (header-only) for the estimator's fixed-size Kalman filter. Never allocates:
# EIGEN_NO_MALLOC turns any heap use inside Eigen into an assertion.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
target_link_libraries(dosekit_flight PUBLIC Eigen3::Eigen)
# EIGEN_DONT_VECTORIZE: Eigen's SSE2 kernels on x86-64 sum the 3x3 products in another order
# than its scalar code (the only code on the Cortex-M7, which has no SIMD for double), so host
# and image rounded differently (one tick of moon-surface in the processor-in-the-loop bench,
# docs/hil.md). PUBLIC: every translation unit must see the same Eigen configuration.
target_compile_definitions(dosekit_flight PUBLIC EIGEN_NO_MALLOC EIGEN_NO_IO EIGEN_DONT_VECTORIZE)

# The flight rules are part of the library's contract, not a developer preference, so they are
# set here rather than in a preset: every build of flightlib, host or cross, obeys them.
target_compile_options(dosekit_flight PRIVATE
  -fno-exceptions -fno-rtti -Wall -Wextra -Wconversion -Wsign-conversion -Wdouble-promotion
  -Wshadow -Werror)
# No fused multiply-add contraction: GCC contracts a*b+c by default in C++ (also under -std=c++23)
# where the target has FMA (Cortex-M7 FPv5, aarch64) and cannot on the x86-64 baseline, so the
# same source would round differently per target. Off, every target computes the same binary64
# operations: the processor-in-the-loop bench checks the Cortex-M7 image bit for bit against the
# host (docs/hil.md).
target_compile_options(dosekit_flight PRIVATE -ffp-contract=off)

# Installed package (component "flight"): static library + headers + exported target, so flight
# software can `find_package(dosekit)` and link `dosekit::flight` (docs/flight-integration.md).
include(GNUInstallDirs)
set_target_properties(dosekit_flight PROPERTIES EXPORT_NAME flight)
install(TARGETS dosekit_flight EXPORT dosekitTargets COMPONENT flight
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT flight)
