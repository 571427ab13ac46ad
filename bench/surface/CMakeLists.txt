# Film module throughput: particle-steps per second on a 10k-triangle torus and on the wedge column.
if(TARGET fountain_surface_impl AND TARGET fountain_testing)
  add_executable(bench_surface bench_surface.cpp)
  target_include_directories(bench_surface PRIVATE ${PROJECT_SOURCE_DIR}/tests/surface)
  target_link_libraries(bench_surface PRIVATE fountain_surface_impl fountain_testing benchmark::benchmark)
  target_compile_definitions(bench_surface PRIVATE FOUNTAIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
