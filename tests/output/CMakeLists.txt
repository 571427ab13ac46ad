# One executable per unit of tools/output, tools/preview and tools/vdb.
function(fountain_output_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # The renderer must not write a shader cache into the home folder.
  gtest_discover_tests(${name} PROPERTIES ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true")
endfunction()

fountain_output_test(test_safe_file fountain_output_io)
fountain_output_test(test_write_behind fountain_output_io)
fountain_output_test(test_adler32 fountain_output_io)
target_link_libraries(test_adler32 PRIVATE ZLIB::ZLIB)
fountain_output_test(test_png_io fountain_output_io)
target_link_libraries(test_png_io PRIVATE PNG::PNG)
fountain_output_test(test_ply_writer fountain_output_io)
fountain_output_test(test_pool_surface fountain_output_io)
fountain_output_test(test_wetmap_atlas fountain_output_io)
fountain_output_test(test_frame_writer fountain_run)
fountain_output_test(test_write_queue fountain_run)
target_link_libraries(test_write_queue PRIVATE TBB::tbb)
fountain_output_test(test_camera fountain_camera)
fountain_output_test(test_film_surface fountain_output_io)
fountain_output_test(test_manifest fountain_output_io)
if(FOUNTAIN_WITH_PREVIEW)
  fountain_output_test(test_renderer fountain_preview)
  fountain_output_test(test_sphere_cull fountain_preview)
endif()
if(FOUNTAIN_WITH_OPENVDB)
  fountain_output_test(test_spray_surface fountain_vdb)
  fountain_output_test(test_spray_sheet fountain_vdb)
  target_link_libraries(test_spray_sheet PRIVATE TBB::tbb)
  # Against OpenVDB's own ParticlesToLevelSet, which the rasteriser replaced.
  list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
  find_package(OpenVDB REQUIRED)
  fountain_output_test(test_sphere_raster fountain_vdb)
  target_link_libraries(test_sphere_raster PRIVATE OpenVDB::openvdb TBB::tbb)
  # Against the velocity grid's plain voxel-by-voxel method.
  fountain_output_test(test_velocity_grid fountain_vdb)
  target_link_libraries(test_velocity_grid PRIVATE OpenVDB::openvdb)
  # Against OpenVDB's own archive writer, byte for byte.
  fountain_output_test(test_vdb_archive fountain_vdb)
  target_link_libraries(test_vdb_archive PRIVATE OpenVDB::openvdb)
endif()

# The output run end to end: the CLI with a test plugin that answers
# fountain.film/1 (a synthetic thickness field).
if(TARGET fountain-engine)
  set(OUTPUT_TEST_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/plugins)
  fountain_add_plugin(test_film plugins/test_film.cpp NO_INSTALL)
  set_target_properties(test_film PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${OUTPUT_TEST_PLUGIN_DIR})
  fountain_output_test(test_output_run fountain_run)
  target_compile_definitions(test_output_run PRIVATE
    FOUNTAIN_ENGINE="$<TARGET_FILE:fountain-engine>"
    FOUNTAIN_TEST_PLUGINS="$<TARGET_FILE:test_film>,$<TARGET_FILE:test_ballistic>"
    FOUNTAIN_TEST_SCENES="${CMAKE_CURRENT_SOURCE_DIR}/scenes")
  target_link_libraries(test_output_run PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(test_output_run test_film test_ballistic fountain-engine)
  # The same run in process: the writer beside the simulation.
  fountain_output_test(test_output_pipeline fountain_run)
  target_compile_definitions(test_output_pipeline PRIVATE
    FOUNTAIN_TEST_PLUGINS="$<TARGET_FILE:test_film>,$<TARGET_FILE:test_ballistic>"
    FOUNTAIN_TEST_SCENES="${CMAKE_CURRENT_SOURCE_DIR}/scenes")
  add_dependencies(test_output_pipeline test_film test_ballistic)
endif()

# The example third-party plugin (examples/plugins/drip.cpp), built in the
# tree too: a module not typed "spray" that answers fountain.drops/1, which
# the output run must surface and colour as spray.
if(TARGET fountain-engine)
  fountain_add_plugin(example_drip ${PROJECT_SOURCE_DIR}/examples/plugins/drip.cpp NO_INSTALL)
  set_target_properties(example_drip PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${OUTPUT_TEST_PLUGIN_DIR})
  target_compile_definitions(test_output_run PRIVATE FOUNTAIN_DRIP_PLUGIN="$<TARGET_FILE:example_drip>")
  add_dependencies(test_output_run example_drip)
endif()
