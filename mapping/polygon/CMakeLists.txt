bsvr_module(NAME bsvr_mapping_polygon DEPS bsvr_core bsvr_io bsvr_mapping_eval)
# Eigen: the 3x3 plane fits; OpenCV (imgproc): rasters, morphology, contours with holes and their
# simplification; VTK's vtkContourTriangulator (FiltersGeneral): polygons with holes to triangles;
# nlohmann_json: polygons.json. All private to this module.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel FiltersGeneral)
target_link_libraries(bsvr_mapping_polygon PRIVATE Eigen3::Eigen ${OpenCV_LIBS} nlohmann_json::nlohmann_json
  VTK::CommonCore VTK::CommonDataModel VTK::FiltersGeneral)
