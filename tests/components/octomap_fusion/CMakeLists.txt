# octomap_fusion tests: the inserter against OctoMap's own insertion (unit), and the plugin
# in-process on DDS (domain 30): self-filter, moved obstacle, .bt files in octomap-tools,
# incremental updates, prior maps.
selfmotion_add_test(octomap_fusion_inserter_test
  SOURCES test_scan_inserter.cpp
  LIBRARIES selfmotion_octomap_fusion_core
  TIMEOUT 60)

selfmotion_add_test(octomap_fusion_component_test
  SOURCES test_fusion_component.cpp
  LIBRARIES selfmotion_octomap_fusion_core selfmotion::geometry selfmotion::testing
  TIMEOUT 120)
target_include_directories(octomap_fusion_component_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(octomap_fusion_component_test selfmotion_octomap_fusion)
