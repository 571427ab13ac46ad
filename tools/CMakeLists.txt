# Writers and renderers (usable without the host), then the CLI.
foreach(dir output preview vdb)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
if(FOUNTAIN_BUILD_ENGINE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fountain-engine/CMakeLists.txt)
  add_subdirectory(fountain-engine)
endif()
