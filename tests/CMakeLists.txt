include(GoogleTest)
# One folder per part; each adds its own test executables.
foreach(dir core geometry surface spray wave output python scenes)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
