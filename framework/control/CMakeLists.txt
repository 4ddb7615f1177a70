# The control-law plugin contract and the inverse-dynamics core the arm-angle laws share.
add_library(selfmotion_control SHARED extended_inverse_dynamics.cpp)
add_library(selfmotion::control ALIAS selfmotion_control)
target_include_directories(selfmotion_control PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/framework/include>)
target_link_libraries(selfmotion_control PUBLIC selfmotion::runtime selfmotion::arm)
target_compile_options(selfmotion_control PRIVATE ${SELFMOTION_WARNINGS})
