# One executable per unit of core/src/geometry.
foreach(unit weld adjacency transform load primitives)
  add_executable(test_geometry_${unit} test_${unit}.cpp)
  target_link_libraries(test_geometry_${unit} PRIVATE fountain_geometry GTest::gtest_main)
  gtest_discover_tests(test_geometry_${unit})
endforeach()
