include(GoogleTest)
# One folder per part; each adds its own test executables.
set(FOUNTAIN_TEST_DIRS "core;geometry;surface;spray;wave;output;scenes" CACHE STRING "Test folders to build")
foreach(dir IN LISTS FOUNTAIN_TEST_DIRS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
