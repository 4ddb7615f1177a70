# Tests mirror the source tree: tests/framework/runtime tests framework/runtime, and so on.
# Every DDS participant a test starts uses the loopback-only configuration (see
# framework/runtime/dds_config.cpp); each test picks its own domain id so that tests running
# side by side never see each other's topics.
selfmotion_add_subdirectories()
