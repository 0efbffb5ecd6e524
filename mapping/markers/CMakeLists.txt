bsvr_module(NAME bsvr_mapping_markers DEPS bsvr_core bsvr_io bsvr_mapping_rgbd bsvr_mapping_mapper)
# OpenCV (contrib aruco: detection; calib3d: solvePnP IPPE_SQUARE; imgproc: the perspective views)
# and nlohmann-json (markers.json): private to this module.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d aruco)
target_link_libraries(bsvr_mapping_markers PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(bsvr_mapping_markers SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
