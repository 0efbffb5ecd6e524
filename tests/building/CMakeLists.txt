bsvr_test(NAME building_tests
  SOURCES DescriptionTest.cpp GenerateTest.cpp FurnitureModelsTest.cpp
  LIBS bsvr_building bsvr_io)
# The marker test decodes the generated textures with OpenCV's ArUco detector.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc aruco)
target_link_libraries(building_tests PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_include_directories(building_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
