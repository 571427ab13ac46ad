# Wave heightfield benchmark; run_bench.py runs it with the numpy reference.
if(NOT TARGET fountain_wave_impl)
  return()
endif()
add_executable(bench_wave bench_wave.cpp)
target_link_libraries(bench_wave PRIVATE fountain_wave_impl benchmark::benchmark TBB::tbb)
