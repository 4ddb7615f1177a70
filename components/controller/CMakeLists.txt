selfmotion_add_plugin(controller SOURCES controller.cpp LIBRARIES selfmotion::control)
