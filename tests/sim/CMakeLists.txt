bsvr_test(NAME sim_tests
  SOURCES SimTestSupport.cpp PinholeProjectionTest.cpp SegmentMapTest.cpp LaserTest.cpp KinematicsTest.cpp
          RgbdTest.cpp PanoramaTest.cpp
  LIBS bsvr_sim bsvr_building bsvr_io)
