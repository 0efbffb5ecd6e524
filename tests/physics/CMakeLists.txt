bsvr_test(NAME physics_tests
          SOURCES WorldTest.cpp EarthquakeTest.cpp
          LIBS bsvr_physics bsvr_io)
