selfmotion_add_plugin(task_monitor SOURCES task_monitor.cpp LIBRARIES selfmotion::arm)
