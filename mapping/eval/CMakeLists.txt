bsvr_module(NAME bsvr_mapping_eval DEPS bsvr_core bsvr_io)
# Eigen's umeyama gives the benchmark's least-squares alignment; nlohmann_json writes the result;
# VTK's vtkStaticCellLocator gives exact point-to-triangle distances for the map evaluation and
# nanoflann (header-only) the k-d tree over the cloud for coverage. All stay private to this module.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel)
target_link_libraries(bsvr_mapping_eval PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json
  VTK::CommonCore VTK::CommonDataModel)
