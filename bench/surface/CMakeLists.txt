# Surface film throughput: particle-steps per second on a 10k-triangle torus.
if(TARGET fountain_surface_impl AND TARGET surface_test_support)
  add_executable(bench_surface bench_surface.cpp)
  target_link_libraries(bench_surface PRIVATE surface_test_support benchmark::benchmark)
endif()
