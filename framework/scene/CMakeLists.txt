# selfmotion_scene: scene files (docs/SCENES.md), the obstacles and the robot's mounting that the
# arm simulator and the depth sensor share. yaml-cpp and Eigen only.
add_library(selfmotion_scene SHARED
  scene.cpp
  scene_loader.cpp)
add_library(selfmotion::scene ALIAS selfmotion_scene)
target_include_directories(selfmotion_scene PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/framework/include>)
target_link_libraries(selfmotion_scene PUBLIC Eigen3::Eigen PRIVATE yaml-cpp)
target_compile_options(selfmotion_scene PRIVATE ${SELFMOTION_WARNINGS})
