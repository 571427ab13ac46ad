# Output speed: preview frames per second and spray surfacing time.
if(NOT TARGET fountain_run)
  return()
endif()
add_executable(bench_output bench_output.cpp)
target_link_libraries(bench_output PRIVATE fountain_run fountain_geometry benchmark::benchmark)
target_compile_definitions(bench_output PRIVATE FOUNTAIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The writer's spray surfacing for a whole shot, from its particle files
# (CPU seconds per stage; bench/RESULTS.md, issue 17 item 5).
if(TARGET fountain_vdb)
  add_executable(surface_shot surface_shot.cpp)
  target_link_libraries(surface_shot PRIVATE fountain_run fountain_vdb TBB::tbb fmt::fmt)
endif()
# The preview's rendering and PNG encoding on a shot's own frames (CPU
# seconds; bench/RESULTS.md, issue 17 item 5).
if(TARGET fountain_vdb AND TARGET fountain_preview)
  add_executable(preview_shot preview_shot.cpp)
  target_link_libraries(preview_shot PRIVATE fountain_run fountain_vdb fountain_preview fmt::fmt)
endif()
