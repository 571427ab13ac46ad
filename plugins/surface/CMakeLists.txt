# Surface film plugin: thin water film on welded triangle meshes (docs/surface.md, docs/physics.md).
# The physics lives in a static PIC library so tests and benchmarks link it
# directly; the plugin itself is one file that exports the ABI entry.
add_library(fountain_surface_impl STATIC
  src/film_mesh.cpp        # per-triangle frames and the (u, v) basis
  src/mesh_search.cpp      # Bullet BVH: nearest point, segment hits
  src/gradient_noise.cpp   # roughness: deterministic 3D vector gradient noise
  src/film_params.cpp      # parameter schema and reading from the host
  src/edge_crossing.cpp    # the walk's per-edge data, worked out at load
  src/edge_walk.cpp        # moving across triangles
  src/wet_map.cpp          # per-triangle wet/dry textures
  src/thickness_field.cpp  # the film's thickness on the texels
  src/field_spread.cpp     # the field's spread terms, a vector at a time
  src/capillary.cpp        # the film's capillary pressure: grad lap h per texel
  src/film_velocity.cpp        # the film's velocity at the kernel's scale (film-level separation)
  src/film_step.cpp        # the particles' step (both models)
  src/spatial_order.cpp    # the particles kept in texel order
  src/film_module.cpp      # the module class behind the C ABI
)
set_target_properties(fountain_surface_impl PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
# The step runs the roughness noise on AVX lanes in a target("avx2") clone;
# its helpers are always inlined, so GCC's note that AVX vectors would
# change a function's ABI never applies. No contraction into FMA, should the
# flags ever allow it: both clones must give the same bits.
set_source_files_properties(src/film_step.cpp PROPERTIES COMPILE_OPTIONS "-Wno-psabi;-ffp-contract=off")
target_include_directories(fountain_surface_impl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(fountain_surface_impl PUBLIC fountain_sdk Eigen3::Eigen TBB::tbb PkgConfig::BULLET)

fountain_add_plugin(fountain_surface SOURCES src/entry.cpp LINK fountain_surface_impl)
