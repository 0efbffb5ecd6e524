bsvr_test(NAME mapping_route_tests
  SOURCES RouteTest.cpp
  LIBS bsvr_mapping_route bsvr_io bsvr_building nlohmann_json::nlohmann_json)
