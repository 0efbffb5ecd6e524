// mapping/mapper: the fused 3D map, a sparse voxel grid (about 1 cm) that averages every
// superimposed frame's points falling into a voxel: position, colour and normal, each weighted by
// the depth noise model (Kinect-class sensors: sigma ~ z^2, so weight 1 / z^4 relative to 1 m).
// Voxels live in a hash map keyed by their integer coordinates, so memory follows the surfaces
// seen, not the building's volume: open addressing (one cache line per look-up) into an array
// of voxels in the order they were first seen (a frame's voxels lie together). Integration order is the only thing that changes the floating
// point sums, so one recording always gives the same map (a resumed run included).
#pragma once
#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "bsvr/core/Image.h"
#include "bsvr/core/PointCloud.h"
#include "bsvr/core/Pose.h"
#include "bsvr/core/Result.h"
#include "bsvr/mapping/rgbd/DepthFrame.h"

namespace bsvr::mapping {

struct VoxelMapOptions {
  double voxelSize = 0.01;  // metres
  int pixelStride = 2;      // integrate every n-th pixel in x and y
  double maxDepth = 3.5;    // metres; farther points are too noisy to fuse at 1 cm
  int minObservations = 2;  // a voxel is output once this many points fell into it
};

class VoxelMap {
 public:
  explicit VoxelMap(const VoxelMapOptions& options = {});

  // Fuses the usable pixels of one frame placed at worldFromCamera; colours from rgb (same size).
  void integrate(const DepthFrame& depth, const core::ImageU8& rgb, const core::Pose& worldFromCamera);

  std::size_t voxelCount() const { return m_voxels.size(); }
  // Voxels with at least minObservations points, as mean position / colour / unit normal, sorted by
  // voxel key so the output does not depend on the hash map's iteration order.
  core::PointCloud extract() const;

  // Checkpoints: the exact accumulator state (binary, versioned); load replaces the content.
  core::Status save(const std::filesystem::path& path) const;
  core::Status load(const std::filesystem::path& path);

  const VoxelMapOptions& options() const { return m_options; }

  struct Voxel {
    float sumW = 0.0f;
    float px = 0, py = 0, pz = 0;  // weighted sums of the offset from the voxel's corner
    float r = 0, g = 0, b = 0;
    float nx = 0, ny = 0, nz = 0;
    std::uint32_t count = 0;
  };

 private:
  VoxelMapOptions m_options;
  struct Slot {
    std::uint64_t key = kEmpty;
    std::uint32_t index = 0;  // into m_voxels
  };
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};  // no voxel key has the top bit set
  std::uint32_t findOrAdd(std::uint64_t key);
  std::optional<std::uint32_t> find(std::uint64_t key) const;
  void rehash(std::size_t slots);
  std::vector<Voxel> m_voxels;
  std::vector<std::uint64_t> m_keys;  // of m_voxels, same order
  std::vector<Slot> m_slots;          // linear probing, a power of two, at most half full
};

}  // namespace bsvr::mapping
