# ground_dem: the 3D DEM simulator that produces reference tables.
file(GLOB DOSEKIT_DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(DOSEKIT_DEM_SOURCES)
  add_library(dosekit_dem STATIC ${DOSEKIT_DEM_SOURCES})
  add_library(dosekit::dem ALIAS dosekit_dem)
  target_include_directories(dosekit_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(dosekit_dem PUBLIC dosekit::flight)
endif()
