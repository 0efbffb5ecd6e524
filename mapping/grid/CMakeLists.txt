bsvr_module(NAME bsvr_mapping_grid DEPS bsvr_core)
# OpenCV's exact Euclidean distance transform (Felzenszwalb-Huttenlocher) builds the likelihood
# field; Eigen solves the scan matcher's normal equations. Both stay private to this module.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
find_package(Eigen3 REQUIRED NO_MODULE)
target_include_directories(bsvr_mapping_grid SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(bsvr_mapping_grid PRIVATE opencv_core opencv_imgproc Eigen3::Eigen)
