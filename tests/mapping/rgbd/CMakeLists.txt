# bsvr_mapping_capture only for the calibration.json round trip (written by RecordingWriter).
file(GLOB rgbd_test_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
bsvr_test(NAME mapping_rgbd_tests SOURCES ${rgbd_test_sources} LIBS bsvr_mapping_rgbd bsvr_mapping_capture bsvr_io)
