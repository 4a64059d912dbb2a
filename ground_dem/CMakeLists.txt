# ground_dem: the 3D DEM simulator that produces reference tables (engine, scenarios, sweeps).
file(GLOB_RECURSE DOSEKIT_DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(DOSEKIT_DEM_SOURCES)
  find_package(OpenMP REQUIRED)
  find_package(SQLite3 REQUIRED)
  find_package(GSL REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
  add_library(dosekit_dem STATIC ${DOSEKIT_DEM_SOURCES})
  add_library(dosekit::dem ALIAS dosekit_dem)
  target_include_directories(dosekit_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_compile_definitions(dosekit_dem PRIVATE DOSEKIT_VERSION_STRING="${DOSEKIT_VERSION_STRING}")
  # The contact-law kernels (src/contact_batch.cpp) must give the scalar law's bits: no FMA
  # contraction (its AVX-512 variant could contract); sqrt without errno and operations
  # without traps, so that the vectoriser may compute both sides of a select (neither changes
  # a value); -O3 in every build type, so that the tests (RelWithDebInfo, -O2) check the same
  # vectorised code that Release runs.
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/contact_batch.cpp PROPERTIES
                              COMPILE_OPTIONS "-O3;-ffp-contract=off;-fno-math-errno;-fno-trapping-math")
  target_link_libraries(dosekit_dem PUBLIC dosekit::flight OpenMP::OpenMP_CXX
                        PRIVATE SQLite::SQLite3 GSL::gsl PkgConfig::TOMLPP)
  # Sweeps spread their cases over MPI ranks when started by mpirun (src/sweep_run.cpp).
  find_package(MPI REQUIRED COMPONENTS C)
  target_link_libraries(dosekit_dem PRIVATE MPI::MPI_C)
endif()
