// The voxel map: fused points lie on the surfaces they came from (within the voxel size and the
// depth noise), colours and normals are averaged, and a checkpoint round trip is exact.
#include <gtest/gtest.h>

#include <optional>

#include "SyntheticRoom.h"
#include "TestSupport.h"
#include "bsvr/mapping/mapper/VoxelMap.h"
#include "bsvr/mapping/rgbd/DepthFrame.h"

using namespace bsvr;

TEST(VoxelMap, FusedPointsLieOnTheSurfacesAndACheckpointRoundTripIsExact) {
  test::SyntheticRoom room;
  room.depthNoise = 0.0005;  // 4.5 mm at the far wall (3.2 m)
  // Three nearby views at 320 x 240: every pixel, and voxels seen once count (the defaults are for
  // 640 x 480 at 30 Hz, where many frames overlap).
  mapping::VoxelMapOptions vo;
  vo.pixelStride = 1;
  vo.minObservations = 1;
  mapping::VoxelMap map(vo);
  for (int i = 0; i < 3; ++i) {
    const core::Pose pose = test::SyntheticRoom::lookAlong({3.2 - 0.1 * i, 2.8, 1.2}, {-1.0, 0.1 * i, -0.2});
    core::ImageU8 rgb;
    core::ImageF depth;
    room.render(pose, 7 + i, rgb, depth);
    map.integrate(mapping::prepareDepthFrame(depth, room.intrinsics), rgb, pose);
  }
  const core::PointCloud cloud = map.extract();
  ASSERT_GT(cloud.size(), 10000u);
  ASSERT_TRUE(cloud.validate());
  double sumSq = 0;
  for (const glm::vec3& p : cloud.positions) {
    const double d = room.surfaceDistance(glm::dvec3(p));
    sumSq += d * d;
  }
  const double rms = std::sqrt(sumSq / cloud.size());
  std::printf("[ measured ] %zu voxels, surface RMS %.4f m\n", cloud.size(), rms);
  // Noise 0.5 mm * z^2, at most 5 mm at 3.2 m, plus at most half the 1 cm voxel's spread where a
  // voxel holds a single point: the RMS must stay below the far wall's noise.
  EXPECT_LT(rms, 0.005);
  // Normals point into the room (towards the camera that saw them): the west wall's face x = 0.
  std::size_t west = 0, westOk = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (cloud.positions[i].x < 0.01f && cloud.positions[i].z > 0.3f && cloud.positions[i].z < 2.3f) {
      ++west;
      westOk += cloud.normals[i].x > 0.9f;
    }
  ASSERT_GT(west, 100u);
  EXPECT_GT(static_cast<double>(westOk) / west, 0.9);

  const auto path = test::scratchDir() / "voxels.bin";
  ASSERT_TRUE(map.save(path));
  mapping::VoxelMap back(vo);
  ASSERT_TRUE(back.load(path));
  const core::PointCloud again = back.extract();
  ASSERT_EQ(again.size(), cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    ASSERT_EQ(again.positions[i], cloud.positions[i]);
    ASSERT_EQ(again.colors[i], cloud.colors[i]);
  }
  // A truncated or foreign checkpoint is refused with the file named.
  { std::FILE* f = std::fopen(path.c_str(), "r+b"); std::fputs("NOTAMAP!", f); std::fclose(f); }
  auto bad = back.load(path);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.message().find("voxels.bin"), std::string::npos) << bad.message();
}

// The hash table grows while integrating and is rebuilt on load: a map continued from a checkpoint
// must equal one that was never saved, voxel for voxel and bit for bit.
TEST(VoxelMap, AMapContinuedFromACheckpointEqualsOneNeverSaved) {
  test::SyntheticRoom room;
  room.depthNoise = 0.0005;
  mapping::VoxelMapOptions vo;
  vo.pixelStride = 1;
  vo.minObservations = 1;
  mapping::VoxelMap straight(vo);
  std::optional<mapping::VoxelMap> resumed;
  const auto path = test::scratchDir() / "voxels-continued.bin";
  for (int i = 0; i < 4; ++i) {
    const core::Pose pose = test::SyntheticRoom::lookAlong({3.2 - 0.2 * i, 2.6, 1.2}, {-1.0, 0.2 * i - 0.3, -0.2});
    core::ImageU8 rgb;
    core::ImageF depth;
    room.render(pose, 11 + i, rgb, depth);
    const mapping::DepthFrame frame = mapping::prepareDepthFrame(depth, room.intrinsics);
    straight.integrate(frame, rgb, pose);
    if (resumed) resumed->integrate(frame, rgb, pose);
    if (i == 1) {
      ASSERT_TRUE(straight.save(path));
      resumed.emplace(vo);
      ASSERT_TRUE(resumed->load(path));
      ASSERT_EQ(resumed->voxelCount(), straight.voxelCount());
    }
  }
  std::printf("[ measured ] %zu voxels\n", straight.voxelCount());
  ASSERT_GT(straight.voxelCount(), 40000u);  // past the table's first growth (32768 voxels)
  ASSERT_EQ(resumed->voxelCount(), straight.voxelCount());
  const core::PointCloud a = straight.extract(), b = resumed->extract();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.positions[i], b.positions[i]);
    ASSERT_EQ(a.colors[i], b.colors[i]);
    ASSERT_EQ(a.normals[i], b.normals[i]);
  }
}
