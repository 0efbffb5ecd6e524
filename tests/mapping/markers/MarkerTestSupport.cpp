#include "MarkerTestSupport.h"

#include <unistd.h>

#include <string>

#include "TestSupport.h"
#include "bsvr/building/Description.h"
#include "bsvr/building/GeneratedBuilding.h"

namespace bsvr::mapping::testing {

std::filesystem::path officeDir() {
  static const std::filesystem::path dir = [] {
    // Per process: ctest runs the tests of this executable as parallel processes.
    const auto d = test::binaryDir() / "test-scratch" / ("markers-office-" + std::to_string(::getpid()));
    auto desc = building::readDescription(test::sourceDir() / "assets/buildings/office");
    BSVR_ASSERT(desc.ok(), desc.message());
    core::SilentProgress progress;
    auto gen = building::generate(*desc, {}, progress);
    BSVR_ASSERT(gen.ok(), gen.message());
    std::filesystem::remove_all(d);
    auto st = building::writeGenerated(*gen, d);
    BSVR_ASSERT(st.ok(), st.message());
    return d;
  }();
  return dir;
}

const std::vector<MarkerTruth3D>& officeMarkers() {
  static const std::vector<MarkerTruth3D> markers = [] {
    auto m = readMarkersJson(officeDir() / "markers.json");
    BSVR_ASSERT(m.ok(), m.message());
    return std::move(m).value();
  }();
  return markers;
}

const MarkerTruth3D& officeMarker(int id) {
  for (const auto& m : officeMarkers())
    if (m.id == id) return m;
  BSVR_ASSERT(false, "no such marker in the office");
  return officeMarkers().front();
}

std::unique_ptr<sim::SimulatedRobot> makeRobot(double x, double y, double yaw, int width) {
  sim::SimOptions o;
  o.noise = false;
  o.panoramaWidth = width;
  o.start = sim::StartPose{x, y, yaw};
  auto r = sim::SimulatedRobot::create(o, officeDir());
  BSVR_ASSERT(r.ok(), r.message());
  return std::move(r).value();
}

}  // namespace bsvr::mapping::testing
