# The simulated depth camera. Its world is the framework's selfmotion::sim (the model the arm
# simulator builds too), so it sees exactly what the simulator simulates.
add_library(selfmotion_depth_camera STATIC depth_camera.cpp)
target_include_directories(selfmotion_depth_camera PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(selfmotion_depth_camera PUBLIC selfmotion::sim)
target_compile_options(selfmotion_depth_camera PRIVATE ${SELFMOTION_WARNINGS})

selfmotion_add_plugin(depth_sensor SOURCES depth_sensor.cpp LIBRARIES selfmotion_depth_camera)
