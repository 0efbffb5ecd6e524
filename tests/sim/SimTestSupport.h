// Shared by the sim tests: the sample office generated once per process into the build tree, and
// robots placed in it. Geometry facts used by the tests come from assets/buildings/office: walls are
// 0.1 m thick around their centre lines, so the meeting room's faces are x = 0.05, x = 7.95,
// y = 0.05 and y = 4.95 (door-meeting: x = 3.3 .. 4.7 in the y = 4.95 face, 2.1 m high).
#pragma once
#include <filesystem>
#include <memory>

#include "bsvr/sim/SimulatedRobot.h"

namespace bsvr::sim::testing {

std::filesystem::path officeDir();
// A robot at (x, y, yaw) in the office; asserts that creation succeeds.
std::unique_ptr<SimulatedRobot> makeRobot(SimOptions options, double x, double y, double yaw);

inline constexpr double kMeetingXMin = 0.05, kMeetingXMax = 7.95, kMeetingYMin = 0.05, kMeetingYMax = 4.95;

}  // namespace bsvr::sim::testing
