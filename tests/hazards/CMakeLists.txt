bsvr_test(NAME hazards_tests
  SOURCES GroundMotionTest.cpp FireTest.cpp SmokeTest.cpp
  LIBS bsvr_hazards)
