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
  target_link_libraries(dosekit_dem PUBLIC dosekit::flight OpenMP::OpenMP_CXX
                        PRIVATE SQLite::SQLite3 GSL::gsl PkgConfig::TOMLPP)
  # Sweeps spread their cases over MPI ranks when started by mpirun (src/sweep_run.cpp).
  find_package(MPI REQUIRED COMPONENTS C)
  target_link_libraries(dosekit_dem PRIVATE MPI::MPI_C)
endif()
