# Spray surfacing with OpenVDB. All OpenVDB code is in spray_surface.cpp (and
# the implementation headers only it includes: sphere_raster.hpp,
# velocity_grid.hpp, vdb_archive.hpp)
# (one heavy translation unit); the public header does not include OpenVDB.
# drop_kernels.cpp (the drops' kernels, Eigen only) has none.
if(NOT FOUNTAIN_WITH_OPENVDB)
  return()
endif()
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(TBB CONFIG REQUIRED)
find_package(OpenVDB REQUIRED)
add_library(fountain_vdb STATIC spray_surface.cpp drop_kernels.cpp)
target_link_libraries(fountain_vdb PUBLIC fountain_output_io PRIVATE OpenVDB::openvdb TBB::tbb)
set_target_properties(fountain_vdb PROPERTIES POSITION_INDEPENDENT_CODE ON)
