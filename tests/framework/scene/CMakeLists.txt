selfmotion_add_test(scene_test SOURCES scene_test.cpp LIBRARIES selfmotion::scene selfmotion::arm TIMEOUT 60)
