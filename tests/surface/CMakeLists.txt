# Film module tests: the module under the real host (fountain_testing's
# ModuleHost, set up in film_setup.hpp) on meshes from fountain_geometry.
if(NOT TARGET fountain_surface_impl OR NOT TARGET fountain_testing)
  return()
endif()

foreach(name incline fold closed_surfaces adhesion edge_flyoff wet_map impact insert gradient_noise determinism module_abi
             nusselt film_hold film_ponds film_curvature film_peel film_capillary field_spread edge_radius velocity_sharing
             film_separation unread_steps spatial_order mesh_search thickness_field)
  add_executable(test_surface_${name} test_${name}.cpp)
  target_include_directories(test_surface_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(test_surface_${name} PRIVATE fountain_surface_impl fountain_testing GTest::gtest_main)
  gtest_discover_tests(test_surface_${name} DISCOVERY_TIMEOUT 30)
endforeach()
# Compares the noise on AVX lanes (see plugins/surface/CMakeLists.txt on -Wpsabi).
set_source_files_properties(test_gradient_noise.cpp PROPERTIES COMPILE_OPTIONS -Wno-psabi)
