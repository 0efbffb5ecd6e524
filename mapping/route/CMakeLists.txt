bsvr_module(NAME bsvr_mapping_route DEPS bsvr_core)
# nanoflann (k-d tree for the wall distance), OpenCV (thinning of the centre lines, drawing) and
# nlohmann_json (route.json) stay private to this module.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc ximgproc)
target_include_directories(bsvr_mapping_route SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(bsvr_mapping_route PRIVATE opencv_core opencv_imgproc opencv_ximgproc
                      nlohmann_json::nlohmann_json)
