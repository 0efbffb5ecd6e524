file(GLOB grid_test_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
bsvr_test(NAME mapping_grid_tests SOURCES ${grid_test_sources} LIBS bsvr_mapping_grid bsvr_building bsvr_io)
