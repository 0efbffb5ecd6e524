// Shared by the marker tests: the sample office (14 floor markers, DICT_4X4_50, 0.2 m) generated
// once per process, its markers.json, and a noise-free simulated robot in it.
#pragma once
#include <filesystem>
#include <memory>
#include <vector>

#include "bsvr/mapping/markers/MarkerMap.h"
#include "bsvr/sim/SimulatedRobot.h"

namespace bsvr::mapping::testing {

std::filesystem::path officeDir();
const std::vector<MarkerTruth3D>& officeMarkers();
const MarkerTruth3D& officeMarker(int id);
// Noise-free robot at (x, y, yaw) with panoramas `width` wide.
std::unique_ptr<sim::SimulatedRobot> makeRobot(double x, double y, double yaw, int width = 2048);

}  // namespace bsvr::mapping::testing
