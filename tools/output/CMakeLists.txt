# Files for renderers. Two libraries so the renderer and the surfacer can use
# the file helpers without a dependency cycle:
#   fountain_output_io  safe writing, PNG, PLY/OBJ writers, wet-map atlases
#   fountain_output     FrameWriter, which drives all outputs per frame
add_library(fountain_output_io STATIC
  safe_file.cpp
  png_io.cpp
  ply_writer.cpp
  pool_surface.cpp
  wetmap_atlas.cpp
  film_surface.cpp
  manifest.cpp
  # The camera is plain geometry: the manifest needs it in builds without
  # the OSMesa renderer too.
  ${PROJECT_SOURCE_DIR}/tools/preview/camera.cpp
)
target_include_directories(fountain_output_io PUBLIC
  ${PROJECT_SOURCE_DIR}/tools        # "output/...", "preview/...", "vdb/..."
  ${PROJECT_SOURCE_DIR}/core/src)    # "geometry/mesh.hpp", "scene/output_settings.hpp"
target_link_libraries(fountain_output_io PUBLIC fountain_sdk Eigen3::Eigen PRIVATE PNG::PNG nlohmann_json::nlohmann_json)
set_target_properties(fountain_output_io PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(fountain_output STATIC frame_writer.cpp)
target_link_libraries(fountain_output PUBLIC fountain_output_io PRIVATE spdlog::spdlog)
set_target_properties(fountain_output PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The optional parts live in sibling folders added after this one; link them
# by name (CMake resolves targets at generate time).
if(FOUNTAIN_WITH_PREVIEW)
  target_link_libraries(fountain_output PUBLIC fountain_preview)
  target_compile_definitions(fountain_output PUBLIC FOUNTAIN_OUTPUT_HAS_PREVIEW=1)
else()
  target_compile_definitions(fountain_output PUBLIC FOUNTAIN_OUTPUT_HAS_PREVIEW=0)
endif()
if(FOUNTAIN_WITH_OPENVDB)
  target_link_libraries(fountain_output PUBLIC fountain_vdb)
  target_compile_definitions(fountain_output PUBLIC FOUNTAIN_OUTPUT_HAS_OPENVDB=1)
else()
  target_compile_definitions(fountain_output PUBLIC FOUNTAIN_OUTPUT_HAS_OPENVDB=0)
endif()
