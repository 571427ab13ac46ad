# The preview camera is plain geometry: the frame writer resolves it for the
# manifest in builds without the renderer too.
add_library(fountain_camera STATIC camera.cpp)
target_link_libraries(fountain_camera PUBLIC fountain_output_io)
set_target_properties(fountain_camera PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Offscreen preview frames through OSMesa (llvmpipe, OpenGL 3.3+ core).
if(NOT FOUNTAIN_WITH_PREVIEW)
  return()
endif()
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
add_library(fountain_preview STATIC
  offscreen_context.cpp
  gl_api.cpp
  renderer.cpp
  shaders.cpp
  sphere_cull.cpp
)
target_link_libraries(fountain_preview PUBLIC fountain_camera PRIVATE PkgConfig::OSMESA)
set_target_properties(fountain_preview PROPERTIES POSITION_INDEPENDENT_CODE ON)
