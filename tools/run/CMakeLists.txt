# A run that writes its outputs, above the writers (tools/output), the
# renderer (tools/preview) and the surfacer (tools/vdb): the frame writer,
# the simulation's snapshot, and OutputRun, shared by the CLI and Python.
add_library(fountain_run STATIC frame_writer.cpp snapshot_of.cpp snapshot_copy.cpp write_queue.cpp output_run.cpp
                              run_timings.cpp step_clock.cpp)
target_link_libraries(fountain_run PUBLIC fountain_core fountain_output_io fountain_camera PRIVATE spdlog::spdlog fmt::fmt TBB::tbb)
set_target_properties(fountain_run PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(FOUNTAIN_WITH_PREVIEW)
  target_link_libraries(fountain_run PUBLIC fountain_preview)
endif()
if(FOUNTAIN_WITH_OPENVDB)
  target_link_libraries(fountain_run PUBLIC fountain_vdb)
endif()
# 0 or 1, for the #if of the frame writer and its tests.
target_compile_definitions(fountain_run PUBLIC FOUNTAIN_OUTPUT_HAS_PREVIEW=$<BOOL:${FOUNTAIN_WITH_PREVIEW}>
                                               FOUNTAIN_OUTPUT_HAS_OPENVDB=$<BOOL:${FOUNTAIN_WITH_OPENVDB}>)
