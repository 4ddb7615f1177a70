selfmotion_add_plugin(gradient_projection SOURCES gradient_projection.cpp LIBRARIES selfmotion::control selfmotion::geometry)
