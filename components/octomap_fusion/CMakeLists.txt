# octomap_fusion: point clouds into an OctoMap. The inserter and the map codec are a static
# library so that the tests and the benchmarks measure the very code the plugin runs; MapState
# (a MapUpdate stream back into an OcTree) is there for the tests and tools that want OctoMap's
# own reading of what the plugin publishes.
find_package(octomap REQUIRED)

add_library(selfmotion_octomap_fusion_core STATIC scan_inserter.cpp map_codec.cpp map_state.cpp)
target_include_directories(selfmotion_octomap_fusion_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(selfmotion_octomap_fusion_core PUBLIC selfmotion::geometry selfmotion::runtime octomap octomath)
target_compile_options(selfmotion_octomap_fusion_core PRIVATE ${SELFMOTION_WARNINGS})

selfmotion_add_plugin(octomap_fusion SOURCES octomap_fusion.cpp LIBRARIES selfmotion_octomap_fusion_core)
