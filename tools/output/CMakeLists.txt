# File writing only: safe writing, PNG, PLY/OBJ writers, stats.jsonl, the
# manifest, pool and film meshes, wet-map atlases. The renderer
# (tools/preview) and the spray surfacer (tools/vdb) use these; the frame
# writer that drives them all per frame is in tools/run.
add_library(fountain_output_io STATIC
  safe_file.cpp
  write_behind.cpp
  png_io.cpp
  adler32.cpp
  ply_writer.cpp
  pool_surface.cpp
  wetmap_atlas.cpp
  film_surface.cpp
  manifest.cpp
  stats_file.cpp
)
target_include_directories(fountain_output_io PUBLIC
  ${PROJECT_SOURCE_DIR}/tools        # "output/...", "preview/...", "vdb/...", "run/..."
  ${PROJECT_SOURCE_DIR}/core/src)    # "geometry/mesh.hpp", "scene/output_settings.hpp"
target_link_libraries(fountain_output_io PUBLIC fountain_sdk Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE PNG::PNG ZLIB::ZLIB)
set_target_properties(fountain_output_io PROPERTIES POSITION_INDEPENDENT_CODE ON)
