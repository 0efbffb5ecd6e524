# Crowd tests: floor plans, floor fields, RiMEA 3.0 verification and empirical checks.
# Other crowd sources (e.g. NavMeshTest.cpp) are appended to CROWD_TEST_SOURCES.
set(CROWD_TEST_SOURCES FloorPlanTest.cpp FloorFieldTest.cpp CrowdTest.cpp RimeaTest.cpp DevicesTest.cpp)
bsvr_test(NAME crowd_tests SOURCES ${CROWD_TEST_SOURCES} LIBS bsvr_crowd)

# NavMesh (helper "navmesh"): its own executable because it also generates the sample office
# (bsvr_building) and should build while the rest of crowd_tests is in flux.
bsvr_test(NAME navmesh_tests SOURCES NavMeshTest.cpp LIBS bsvr_crowd bsvr_building)
