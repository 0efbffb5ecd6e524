bsvr_module(NAME bsvr_mapping_mapper DEPS bsvr_core bsvr_io bsvr_mapping_grid bsvr_mapping_rgbd bsvr_mapping_eval)
# Eigen: the superimposition's Gauss-Newton and the feature RANSAC (umeyama); nanoflann: the
# target frames' k-d trees; nlohmann-json: map.json, report.json and checkpoints. All private.
find_package(Eigen3 REQUIRED NO_MODULE)
target_link_libraries(bsvr_mapping_mapper PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
target_link_libraries(bsvr_mapping_mapper PRIVATE Threads::Threads)
