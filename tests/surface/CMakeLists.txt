# Surface film tests: the module is driven through its C descriptor by a
# fake host (fake_host, film_harness) on meshes from fountain_geometry.
if(NOT TARGET fountain_surface_impl OR NOT TARGET fountain_geometry)
  return()
endif()
add_library(surface_test_support STATIC fake_host.cpp film_harness.cpp)
target_include_directories(surface_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(surface_test_support PUBLIC fountain_surface_impl fountain_geometry GTest::gtest)

foreach(name incline fold closed_surfaces adhesion edge_flyoff wet_map impact insert gradient_noise determinism module_abi
             nusselt film_hold film_ponds)
  add_executable(test_surface_${name} test_${name}.cpp)
  target_link_libraries(test_surface_${name} PRIVATE surface_test_support GTest::gtest_main)
  gtest_discover_tests(test_surface_${name} DISCOVERY_TIMEOUT 30)
endforeach()
# Compares the noise on AVX lanes (see plugins/surface/CMakeLists.txt on -Wpsabi).
set_source_files_properties(test_gradient_noise.cpp PROPERTIES COMPILE_OPTIONS -Wno-psabi)
