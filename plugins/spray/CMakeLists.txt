# The spray plugin: physics in a static library (linked by the plugin, the
# tests and the benchmark), the plugin itself only exports the entry.
add_library(fountain_spray_impl STATIC
  src/cell_slab.cpp       # per-cell bound of the mesh's pieces
  src/occupancy_grid.cpp  # broad phase cells per collider
  src/collider_set.cpp    # Bullet world, BVH shapes, segment casts
  src/contact_regions.cpp # per triangle: where only a few triangles can be hit
  src/spray_params.cpp    # parameter schema and reading
  src/free_flight.cpp     # vectorised drag-free flight (the fast path)
  src/spray_step.cpp      # flight, bounces, culling (TBB)
  src/spray_module.cpp    # the module class
)
# The vectorised flight must give Flight's bits: no contraction into FMA.
set_source_files_properties(src/free_flight.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_include_directories(fountain_spray_impl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(fountain_spray_impl PUBLIC fountain_sdk Eigen3::Eigen PkgConfig::BULLET TBB::tbb)
set_target_properties(fountain_spray_impl PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

fountain_add_plugin(fountain_spray SOURCES src/entry.cpp LINK fountain_spray_impl)
