# The host end of the PPSeCo bus (docs/components/ppseco_driver.md).
selfmotion_add_plugin(ppseco_driver
  SOURCES ppseco_driver.cpp driver_reporting.cpp driver_rejections.cpp bus_link.cpp command_check.cpp
  LIBRARIES selfmotion::ppseco selfmotion::arm)
