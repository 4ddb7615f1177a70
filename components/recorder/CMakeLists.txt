selfmotion_add_plugin(recorder SOURCES recorder.cpp LIBRARIES selfmotion::recording)
