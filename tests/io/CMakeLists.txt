find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
bsvr_test(NAME io_tests
  SOURCES ImageTest.cpp GltfTest.cpp MeshImportTest.cpp PlyTest.cpp MapServerTest.cpp TumTest.cpp
  LIBS bsvr_io opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json)
target_include_directories(io_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
