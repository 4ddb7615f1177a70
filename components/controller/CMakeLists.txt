selfmotion_add_plugin(controller SOURCES controller.cpp controller_qos.cpp LIBRARIES selfmotion::control)
