# Tests of the distance-geometry library against independent oracles: FCL 0.7 on primitives,
# ternary searches, dense sampling and analytic cases.
find_package(fcl REQUIRED)

selfmotion_add_test(test_geometry
  SOURCES test_primitives.cpp test_distance_query.cpp test_arm_geometry.cpp test_voxel_clusters.cpp
  LIBRARIES selfmotion::geometry fcl
  TIMEOUT 120)

selfmotion_add_test(test_geometry_no_allocation
  SOURCES test_query_no_allocation.cpp ${PROJECT_SOURCE_DIR}/tests/support/malloc_counter.c
  LIBRARIES selfmotion::geometry
  TIMEOUT 60)

# The map stream read without a tree (OccupiedMap) against OctoMap's own reading and trees.
find_package(octomap REQUIRED)
selfmotion_add_test(test_occupied_map SOURCES occupied_map_test.cpp LIBRARIES selfmotion::geometry octomap octomath TIMEOUT 60)
