# The core's per-step overhead at 100k particles (bench/RESULTS.md, "Core
# overhead"): trivial modules of its own, and the built-in spray plugin when
# it is built.
if(NOT TARGET fountain_core)
  return()
endif()

set(BENCH_CORE_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/plugins)
fountain_add_plugin(bench_null_plugin bench_null_plugin.cpp NO_INSTALL)
set_target_properties(bench_null_plugin PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${BENCH_CORE_PLUGIN_DIR})

add_executable(bench_core bench_core.cpp)
target_link_libraries(bench_core PRIVATE fountain_core benchmark::benchmark fmt::fmt)
target_compile_definitions(bench_core PRIVATE
  FOUNTAIN_BENCH_PLUGIN_DIR="${BENCH_CORE_PLUGIN_DIR}"
  FOUNTAIN_SCENE_DIR="${PROJECT_SOURCE_DIR}/scenes")
add_dependencies(bench_core bench_null_plugin)
if(TARGET fountain_spray)
  add_dependencies(bench_core fountain_spray)
endif()

# Loading cost against mesh size and emitter count (bench/RESULTS.md, "Cost in proportion").
if(TARGET fountain_surface)
  add_executable(bench_load bench_load.cpp)
  target_link_libraries(bench_load PRIVATE fountain_core benchmark::benchmark fmt::fmt)
  target_compile_definitions(bench_load PRIVATE FOUNTAIN_SURFACE_PLUGIN_DIR="$<TARGET_FILE_DIR:fountain_surface>")
  add_dependencies(bench_load fountain_surface)
endif()
