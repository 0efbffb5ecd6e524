bsvr_module(NAME bsvr_mapping_rgbd DEPS bsvr_core bsvr_io)
# OpenCV: ORB features and matching, undistortion for the per-pixel ray table, min/max filters for the
# boundary mask. Eigen: the floor plane's least-squares refit. nlohmann-json: calibration.json.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc features2d calib3d)
find_package(Eigen3 REQUIRED NO_MODULE)
target_include_directories(bsvr_mapping_rgbd SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(bsvr_mapping_rgbd PRIVATE opencv_core opencv_imgproc opencv_features2d opencv_calib3d
                                                Eigen3::Eigen nlohmann_json::nlohmann_json)
