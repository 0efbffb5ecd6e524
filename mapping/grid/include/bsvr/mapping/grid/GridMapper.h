// mapping/grid: log-odds occupancy-grid mapping from 2D laser scans at known poses (the paper's
// section III map). Each valid beam lowers the log-odds of the cells it crosses (free) and raises the
// cell of its endpoint (occupied); a beam without a return (NaN or beyond rangeMax) clears free space
// up to Options::noReturnClearRange and adds no hit. Cells never touched keep log-odds 0 (unknown).
//
// Extent: by default the map grows as the robot explores (in chunks, so a growth is rare and the
// cell content is kept; the origin stays axis-aligned and moves in whole cells). With fixedBounds
// the extent is given up front (e.g. to compare cell for cell with a ground-truth grid) and rays are
// clipped to it.
//
// Sub-cell walls: with trackHitMeans the mapper also keeps, per cell, the running mean of the beam
// endpoints that hit it (in cell units from the cell's corner). A wall's true position lies anywhere
// inside its cells; the mean endpoint recovers it to well below a cell, which is what lets the scan
// matcher align to walls instead of to cell centres (see LikelihoodField's CellHitMeans).
#pragma once
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "bsvr/core/OccupancyGrid.h"
#include "bsvr/core/Pose.h"
#include "bsvr/core/Result.h"
#include "bsvr/core/RobotPlatform.h"

namespace bsvr::mapping {

struct GridMapperOptions {
  double resolution = 0.05;     // metres per cell
  float logOddsOccupied = 0.85f;  // added at a beam's endpoint cell
  float logOddsFree = -0.4f;      // added to every cell a beam crosses before its endpoint
  float logOddsMin = -4.0f, logOddsMax = 4.0f;  // clamping keeps the map able to change its mind
  // A beam without a return clears free space this far (metres, also capped at the scan's rangeMax);
  // 0 disables clearing by no-return beams.
  double noReturnClearRange = 5.0;
  // Free updates stop this far (metres) short of the endpoint so that beams grazing a wall do not
  // erase its cells; 0 updates every crossed cell.
  double freeStopShort = 0.0;
  // Fixed extent: world-aligned rectangle [min, max] (metres). Unset = the map grows.
  struct Bounds {
    glm::dvec2 min{0.0}, max{0.0};
  };
  std::optional<Bounds> fixedBounds;
  // Growing maps: initial half-size around the first scan's pose and the margin added on each growth.
  double initialHalfExtent = 10.0;
  double growthMargin = 10.0;
  double maxExtent = 2000.0;  // metres; a growing map never gets wider or taller than this
  // Keep the per-cell mean of the endpoints that hit each cell (12 bytes per cell).
  bool trackHitMeans = false;
  // The mean weighs at most this many hits, so later (better aligned) scans keep moving it.
  int hitMeanWindow = 200;
};

class GridMapper {
 public:
  explicit GridMapper(const GridMapperOptions& options = {});

  // Integrates one scan taken with the robot base at basePose (map frame; only x, y, yaw are used).
  // Invalid beams are ignored as described above; an empty scan changes nothing. Fails, changing
  // nothing, when the pose is not finite or a growing map would exceed maxExtent; a fixed map clips
  // the beams to its bounds (a pose outside them changes only the cells its beams cross).
  core::Status integrate(const core::LaserScan& scan, const core::Pose& basePose);

  // Cells at log-odds 0 are unknown. Empty until the first integrate() of a growing map.
  const core::OccupancyGrid& grid() const { return m_grid; }
  const GridMapperOptions& options() const { return m_options; }
  std::size_t integratedScans() const { return m_scans; }
  std::size_t integratedBeams() const { return m_beams; }
  // Per cell (grid().index() order): x, y the mean endpoint of the hits in cell units from the cell's
  // lower corner (each in [0, 1)), z the number of hits it weighs (capped at hitMeanWindow; 0 for
  // cells never hit, whose x, y are meaningless). Empty without trackHitMeans.
  const std::vector<glm::vec3>& hitMeans() const { return m_hitMean; }

 private:
  core::Status ensureContains(const glm::dvec2& lo, const glm::dvec2& hi);
  void resetHitMeans();
  void traceBeam(const glm::dvec2& from, const glm::dvec2& to, bool hit, double freeLength);

  GridMapperOptions m_options;
  core::OccupancyGrid m_grid;
  std::vector<glm::vec3> m_hitMean;  // per cell, see hitMeans()
  std::size_t m_scans = 0;
  std::size_t m_beams = 0;
};

}  // namespace bsvr::mapping
