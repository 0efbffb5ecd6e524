bsvr_test(NAME mapping_polygon_tests
          SOURCES PolygonizerTest.cpp
          LIBS bsvr_mapping_polygon bsvr_mapping_eval bsvr_io nlohmann_json::nlohmann_json)
