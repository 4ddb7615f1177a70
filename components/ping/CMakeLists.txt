selfmotion_add_plugin(ping SOURCES ping.cpp)
