#include "SimTestSupport.h"

#include <gtest/gtest.h>

#include "TestSupport.h"
#include "bsvr/building/Description.h"
#include "bsvr/building/GeneratedBuilding.h"

namespace bsvr::sim::testing {

std::filesystem::path officeDir() {
  static const std::filesystem::path dir = [] {
    const auto d = test::binaryDir() / "test-scratch" / "sim-office";
    auto desc = building::readDescription(test::sourceDir() / "assets/buildings/office");
    BSVR_ASSERT(desc.ok(), desc.message());
    core::SilentProgress progress;
    auto gen = building::generate(*desc, {}, progress);
    BSVR_ASSERT(gen.ok(), gen.message());
    auto st = building::writeGenerated(*gen, d);
    BSVR_ASSERT(st.ok(), st.message());
    return d;
  }();
  return dir;
}

std::unique_ptr<SimulatedRobot> makeRobot(SimOptions options, double x, double y, double yaw) {
  options.start = StartPose{x, y, yaw};
  auto r = SimulatedRobot::create(options, officeDir());
  BSVR_ASSERT(r.ok(), r.message());
  return std::move(r).value();
}

}  // namespace bsvr::sim::testing
