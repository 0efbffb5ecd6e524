bsvr_module(NAME bsvr_io DEPS bsvr_core)
# Every codec library stays private to this module (no third-party type in the public headers).
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs imgproc)
find_package(assimp REQUIRED)
find_package(yaml-cpp REQUIRED)
# tinygltf is compiled here (TinyGltfImpl.cpp) without stb: images go through OpenCV instead.
target_include_directories(bsvr_io SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(bsvr_io PRIVATE opencv_core opencv_imgcodecs opencv_imgproc
                      assimp::assimp yaml-cpp nlohmann_json::nlohmann_json)
