# Welded meshes with adjacency (assimp loading). Shared by the host and tests.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mesh.cpp)
  add_library(fountain_geometry STATIC
    transform.cpp   # Transform, transform_mesh
    weld.cpp        # hash-grid welding
    adjacency.cpp   # edge neighbours
    mesh.cpp        # build_mesh, Mesh::view
    load.cpp        # load_mesh (assimp)
    primitives.cpp  # planes, boxes, spheres, tori, folds
  )
  target_include_directories(fountain_geometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_link_libraries(fountain_geometry PUBLIC fountain_sdk Eigen3::Eigen PRIVATE assimp::assimp)
endif()
