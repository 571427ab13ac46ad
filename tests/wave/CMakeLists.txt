# Wave heightfield tests: the solver, regions and footprints, and the
# module driven through a fake host (class API and C ABI).
if(NOT TARGET fountain_wave)
  return()
endif()
add_library(wave_fake_host STATIC fake_host.cpp)
target_link_libraries(wave_fake_host PUBLIC fountain_wave_impl)

foreach(unit solver region footprint wave_module bowls)
  add_executable(test_wave_${unit} test_${unit}.cpp)
  target_link_libraries(test_wave_${unit} PRIVATE wave_fake_host GTest::gtest_main)
  gtest_discover_tests(test_wave_${unit} DISCOVERY_TIMEOUT 30)
endforeach()
target_compile_definitions(test_wave_wave_module PRIVATE WAVE_PLUGIN_PATH="$<TARGET_FILE:fountain_wave>")
target_link_libraries(test_wave_wave_module PRIVATE ${CMAKE_DL_LIBS})
add_dependencies(test_wave_wave_module fountain_wave)

# The core's ledger around the module, in a scene the engine runs.
if(TARGET fountain_core AND TARGET fountain_spray AND TARGET fountain_surface)
  add_executable(test_wave_ledger test_wave_ledger.cpp)
  target_link_libraries(test_wave_ledger PRIVATE fountain_core GTest::gtest_main)
  add_dependencies(test_wave_ledger fountain_spray fountain_surface fountain_wave)
  gtest_discover_tests(test_wave_ledger DISCOVERY_TIMEOUT 30)
endif()
