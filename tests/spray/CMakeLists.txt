# Spray plugin tests: one executable per unit; the module under the real
# host (fountain_testing's ModuleHost, set up in spray_setup.hpp).
if(NOT TARGET fountain_spray_impl OR NOT TARGET fountain_testing)
  return()
endif()
foreach(unit ballistics free_flight occupancy_grid collider_set contact_cache kept_contact spray_step spray_module plugin_entry)
  add_executable(test_spray_${unit} test_${unit}.cpp)
  target_include_directories(test_spray_${unit} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(test_spray_${unit} PRIVATE fountain_spray_impl fountain_testing GTest::gtest_main ${CMAKE_DL_LIBS})
  gtest_discover_tests(test_spray_${unit} DISCOVERY_TIMEOUT 30)
endforeach()
add_dependencies(test_spray_plugin_entry fountain_spray)
target_compile_definitions(test_spray_plugin_entry PRIVATE FOUNTAIN_SPRAY_PLUGIN="$<TARGET_FILE:fountain_spray>")

# Nozzles through the host into the spray plugin (needs the core).
if(TARGET fountain_core AND TARGET fountain_wave AND TARGET fountain_surface)
  add_executable(test_spray_nozzle_flight test_nozzle_flight.cpp)
  target_link_libraries(test_spray_nozzle_flight PRIVATE fountain_core GTest::gtest_main)
  add_dependencies(test_spray_nozzle_flight fountain_spray fountain_wave fountain_surface)
  target_compile_definitions(test_spray_nozzle_flight PRIVATE FOUNTAIN_SCENE_DIR="${PROJECT_SOURCE_DIR}/scenes")
  gtest_discover_tests(test_spray_nozzle_flight DISCOVERY_TIMEOUT 30)

  # Restarting from a spray state of another plugin version.
  add_executable(test_spray_restart test_spray_restart.cpp)
  target_link_libraries(test_spray_restart PRIVATE fountain_core GTest::gtest_main)
  add_dependencies(test_spray_restart fountain_spray)
  gtest_discover_tests(test_spray_restart DISCOVERY_TIMEOUT 30)
endif()
