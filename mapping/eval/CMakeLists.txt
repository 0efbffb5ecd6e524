bsvr_module(NAME bsvr_mapping_eval DEPS bsvr_core bsvr_io)
# Eigen's umeyama gives the benchmark's least-squares alignment; nlohmann_json writes the result.
# Both stay private to this module.
find_package(Eigen3 REQUIRED NO_MODULE)
target_link_libraries(bsvr_mapping_eval PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
