# ground_dem: the 3D DEM simulator that produces the reference tables, in three targets that
# depend only downwards:
#   dosekit::dem_engine  particles, walls, contact laws, neighbour list, integrator (OpenMP only)
#   dosekit::dem_case    scenarios, CaseConfig, one run, outputs, checkpoints (TOML, GSL)
#   dosekit::dem_sweep   campaigns, the SQLite store, MPI dispatch, fits (SQLite, GSL, MPI)
# dosekit::dem is all three.
find_package(OpenMP REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(GSL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(MPI REQUIRED COMPONENTS C)

file(GLOB DOSEKIT_DEM_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/engine/*.cpp)
file(GLOB_RECURSE DOSEKIT_DEM_CASE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/case/*.cpp)
file(GLOB DOSEKIT_DEM_SWEEP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/sweep/*.cpp)

add_library(dosekit_dem_engine STATIC ${DOSEKIT_DEM_ENGINE_SOURCES})
add_library(dosekit::dem_engine ALIAS dosekit_dem_engine)
target_include_directories(dosekit_dem_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dosekit_dem_engine PUBLIC dosekit::flight OpenMP::OpenMP_CXX)
# The contact-law kernels (src/engine/contact_batch.cpp) must give the scalar law's bits: no
# FMA contraction (its AVX-512 variant could contract); sqrt without errno and operations
# without traps, so that the vectoriser may compute both sides of a select (neither changes a
# value); -O3 in every build type, so that the tests (RelWithDebInfo, -O2) check the same
# vectorised code that Release runs.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/engine/contact_batch.cpp PROPERTIES
                            COMPILE_OPTIONS "-O3;-ffp-contract=off;-fno-math-errno;-fno-trapping-math")

add_library(dosekit_dem_case STATIC ${DOSEKIT_DEM_CASE_SOURCES})
add_library(dosekit::dem_case ALIAS dosekit_dem_case)
target_link_libraries(dosekit_dem_case PUBLIC dosekit::dem_engine
                      PRIVATE GSL::gsl PkgConfig::TOMLPP)
target_compile_definitions(dosekit_dem_case PRIVATE DOSEKIT_VERSION_STRING="${DOSEKIT_VERSION_STRING}")

add_library(dosekit_dem_sweep STATIC ${DOSEKIT_DEM_SWEEP_SOURCES})
add_library(dosekit::dem_sweep ALIAS dosekit_dem_sweep)
target_link_libraries(dosekit_dem_sweep PUBLIC dosekit::dem_case
                      PRIVATE SQLite::SQLite3 GSL::gsl PkgConfig::TOMLPP MPI::MPI_C)

add_library(dosekit_dem INTERFACE)
add_library(dosekit::dem ALIAS dosekit_dem)
target_link_libraries(dosekit_dem INTERFACE dosekit::dem_engine dosekit::dem_case
                      dosekit::dem_sweep)
