# Tests of framework/ppseco.
selfmotion_add_test(ppseco_codec_test
  SOURCES crc32c_test.cpp codec_layout_test.cpp codec_roundtrip_test.cpp codec_errors_test.cpp
  LIBRARIES selfmotion::ppseco
  LABELS ppseco
  TIMEOUT 60)
