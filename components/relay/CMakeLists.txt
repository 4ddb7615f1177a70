selfmotion_add_plugin(relay SOURCES relay.cpp)
