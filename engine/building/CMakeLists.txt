bsvr_module(NAME bsvr_building DEPS bsvr_core bsvr_io)
# OpenCV draws the ArUco marker images and the procedural textures; it stays private to this module.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc aruco)
target_link_libraries(bsvr_building PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_include_directories(bsvr_building SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
