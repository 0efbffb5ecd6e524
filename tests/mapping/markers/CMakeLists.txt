bsvr_test(NAME mapping_markers_tests
          SOURCES MarkerDetectorTest.cpp MarkerMapTest.cpp MarkerTestSupport.cpp
          LIBS bsvr_mapping_markers bsvr_mapping_capture bsvr_mapping_rgbd bsvr_sim bsvr_building bsvr_io)
