selfmotion_add_plugin(controller SOURCES controller.cpp controller_qos.cpp controller_preflight.cpp LIBRARIES selfmotion::control)
