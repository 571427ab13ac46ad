# Output speed: preview frames per second and spray surfacing time.
if(NOT TARGET fountain_output)
  return()
endif()
add_executable(bench_output bench_output.cpp)
target_link_libraries(bench_output PRIVATE fountain_output benchmark::benchmark)
