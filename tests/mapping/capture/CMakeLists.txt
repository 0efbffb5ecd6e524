bsvr_test(NAME mapping_capture_tests
  SOURCES NavigationTest.cpp CaptureSessionTest.cpp
  LIBS bsvr_mapping_capture bsvr_io)
