# The distance-geometry library: exact closest points between capsules, triangles and boxes,
# the arm's capsules and arm plane from a YAML file, voxel obstacles and the distance query, a
# scene's primitives as known obstacles, and the fused map's stream read into voxels.
add_library(selfmotion_geometry SHARED
  arm_geometry.cpp
  distance_query.cpp
  key_index.cpp
  known_obstacles.cpp
  occupied_map.cpp
  primitives.cpp
  voxel_obstacles.cpp)
add_library(selfmotion::geometry ALIAS selfmotion_geometry)
target_include_directories(selfmotion_geometry PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/framework/include>)
target_link_libraries(selfmotion_geometry PUBLIC selfmotion::arm selfmotion::scene Eigen3::Eigen PRIVATE yaml-cpp)
target_compile_options(selfmotion_geometry PRIVATE ${SELFMOTION_WARNINGS})
