find_package(OpenCV REQUIRED COMPONENTS core calib3d)
bsvr_test(NAME core_tests
  SOURCES PoseTest.cpp CameraIntrinsicsTest.cpp DataTypesTest.cpp
  LIBS bsvr_core ${OpenCV_LIBS})
target_include_directories(core_tests PRIVATE ${OpenCV_INCLUDE_DIRS})
