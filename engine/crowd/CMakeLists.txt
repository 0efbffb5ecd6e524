# engine/crowd: floor plans, floor fields and the pedestrian model (helper "crowd");
# the Recast/Detour navmesh part appends its own lines below (helper "navmesh").
bsvr_module(NAME bsvr_crowd DEPS bsvr_core bsvr_io)
target_link_libraries(bsvr_crowd PRIVATE nlohmann_json::nlohmann_json Threads::Threads)

# Recast/Detour (helper "navmesh"): Debian librecast-dev ships no CMake config; NavMesh.cpp includes
# <recastnavigation/...> from the system include dir.
find_path(RECAST_INCLUDE_DIR recastnavigation/Recast.h REQUIRED)
find_library(RECAST_LIBRARY Recast REQUIRED)
find_library(DETOUR_LIBRARY Detour REQUIRED)
find_library(DETOUR_CROWD_LIBRARY DetourCrowd REQUIRED)
target_include_directories(bsvr_crowd SYSTEM PRIVATE ${RECAST_INCLUDE_DIR})
target_link_libraries(bsvr_crowd PRIVATE ${DETOUR_CROWD_LIBRARY} ${DETOUR_LIBRARY} ${RECAST_LIBRARY})
