# Tests of framework/ppseco: four GoogleTest binaries.
selfmotion_add_test(ppseco_codec_test
  SOURCES crc32c_test.cpp codec_layout_test.cpp codec_roundtrip_test.cpp codec_errors_test.cpp
  LIBRARIES selfmotion::ppseco
  LABELS ppseco
  TIMEOUT 60)
selfmotion_add_test(ppseco_transport_test
  SOURCES udp_transport_test.cpp device_transport_test.cpp
  LIBRARIES selfmotion::ppseco
  LABELS ppseco
  TIMEOUT 60)
selfmotion_add_test(ppseco_driver_test
  SOURCES driver_state_machine_test.cpp driver_invariants_test.cpp command_builder_test.cpp
          link_counters_test.cpp
  LIBRARIES selfmotion::ppseco
  LABELS ppseco
  TIMEOUT 60)
# Its own binary: it replaces the global operator new to count allocations.
selfmotion_add_test(ppseco_realtime_test
  SOURCES realtime_test.cpp
  LIBRARIES selfmotion::ppseco
  LABELS ppseco
  TIMEOUT 60)
