// mapping/grid: the likelihood-field laser model of AMCL / Probabilistic Robotics (ch. 6.4) on an
// occupancy grid. It owns an exact Euclidean distance transform (distance from every cell centre to
// the nearest Occupied cell centre, capped at maxDistance) and the per-cell beam log-likelihood
//   log(zHit * exp(-d^2 / (2 sigmaHit^2)) + zRand / randomRange)   (AMCL's unnormalised form),
// precomputed so a particle's weight costs one lookup per beam. The scan matcher uses the same field
// with bilinear interpolation for sub-cell accuracy.
//
// Sub-cell walls: built with the mapper's per-cell mean hit positions (GridMapper::hitMeans()), the
// field also keeps, for every cell, the nearest wall cell's mean endpoint and the wall's normal (from
// the hits of its neighbourhood), and wallDistance() measures from a point to that wall
// line. Distances between cell centres are quantised to the cell, so a matcher using them pulls
// endpoints to cell centres (a bias of up to half a cell); the point-to-line distance has no such bias.
#pragma once
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <vector>

#include "bsvr/core/OccupancyGrid.h"
#include "bsvr/core/Pose.h"
#include "bsvr/core/Result.h"
#include "bsvr/core/RobotPlatform.h"
#include "bsvr/mapping/grid/PlanarPose.h"

namespace bsvr::mapping {

struct LikelihoodFieldOptions {
  double sigmaHit = 0.08;     // metres; std-dev of the endpoint's distance to the nearest wall
  double zHit = 0.9;          // weight of the Gaussian hit model
  double zRand = 0.1;         // weight of the uniform random-measurement model
  double randomRange = 30.0;  // metres; the uniform model's support (the laser's maximum range)
  double maxDistance = 2.0;   // metres; distances are capped here (AMCL's laser_likelihood_max_dist)
  // Unknown cells inside the map count as free (false) or as walls (true) in the distance transform.
  bool unknownIsOccupied = false;
  // Sub-cell walls: a wall cell's point and normal are fitted to the hits of every cell within this
  // radius (metres), not only to the wall cells': range noise spreads a wall's endpoints over cells
  // in front of and behind it, and the cells that end up Occupied hold a biased part of them.
  double wallFitRadius = 0.07;
};

// Per grid cell (grid.index() order): x, y the mean endpoint of the hits in cell units from the
// cell's lower corner, z the number of hits (0: none), as GridMapper::hitMeans() keeps them.
using CellHitMeans = std::vector<glm::vec3>;

// Sub-cell walls of a grid that was not mapped from hits (a floor plan's or a building's grid, a
// map made elsewhere): each Occupied cell's wall surface is taken on its edges towards Free
// 4-neighbours — the mean of those edges' midpoints, with z the number of such edges — which is
// where a wall lies when cells are Occupied because their centre is inside it. Matching to cell
// centres instead pulls every endpoint half a cell into the wall.
CellHitMeans boundaryHitMeans(const core::OccupancyGrid& grid);

class LikelihoodField {
 public:
  // Fails when the grid is empty or has no Occupied cell (nothing to localise against).
  static core::Result<LikelihoodField> create(const core::OccupancyGrid& grid, const LikelihoodFieldOptions& options = {});
  // With sub-cell wall positions (see above); wall cells without a mean use their centre. Also fails
  // when hitMeans does not have one entry per cell.
  static core::Result<LikelihoodField> create(const core::OccupancyGrid& grid, const CellHitMeans& hitMeans,
                                              const LikelihoodFieldOptions& options = {});

  const core::OccupancyGrid& grid() const { return m_grid; }
  const LikelihoodFieldOptions& options() const { return m_options; }

  // Distance (metres, capped at maxDistance) from the cell containing `world` to the nearest
  // occupied cell; maxDistance outside the map.
  double distance(const glm::dvec2& world) const;
  // Bilinear interpolation of the cell-centre distances; the gradient (d distance / d world) is
  // written when asked. Outside the map: maxDistance and a zero gradient.
  double interpolatedDistance(const glm::dvec2& world, glm::dvec2* gradient = nullptr) const;
  // Log-likelihood of one beam endpoint at `world`.
  double endpointLogLikelihood(const glm::dvec2& world) const;

  // Sum of endpoint log-likelihoods over every beamStride-th valid beam of the scan with the base at
  // basePose. Beams without a return (NaN, < rangeMin, > rangeMax) are skipped, as in AMCL. An
  // empty scan gives 0. beamStride < 1 is treated as 1.
  double logLikelihood(const core::LaserScan& scan, const core::Pose& basePose, int beamStride = 1) const;

  // Endpoints (base frame, metres) of every beamStride-th valid beam of a scan; the filter and the
  // matcher compute them once per scan and then place them at many candidate poses.
  static std::vector<glm::dvec2> baseEndpoints(const core::LaserScan& scan, int beamStride = 1);
  // Sum of endpoint log-likelihoods of base-frame points with the base at `pose`.
  double logLikelihood(const std::vector<glm::dvec2>& basePoints, const PlanarPose& pose) const;

  // True when built with hit means: wallDistance() then measures to sub-cell wall lines.
  bool hasWallPoints() const { return !m_nearestWall.empty(); }
  // Distance from `world` to the wall line through the nearest wall cell's mean endpoint (to the
  // point itself where no normal could be fitted), with its gradient; `pointDistance` receives the
  // distance to that point (the correspondence distance). Without hit means it is
  // interpolatedDistance(). Outside the map: maxDistance, a zero gradient.
  double wallDistance(const glm::dvec2& world, glm::dvec2* gradient = nullptr, double* pointDistance = nullptr) const;

  // True when the cell containing `world` is Free in the grid.
  bool isFree(const glm::dvec2& world) const;

 private:
  LikelihoodField() = default;
  static core::Result<LikelihoodField> build(const core::OccupancyGrid& grid, const CellHitMeans* hitMeans,
                                             const LikelihoodFieldOptions& options);

  core::OccupancyGrid m_grid;
  LikelihoodFieldOptions m_options;
  std::vector<float> m_distance;       // metres, per cell
  std::vector<float> m_logLikelihood;  // per cell
  float m_outsideLogLikelihood = 0.0f;
  // Sub-cell walls (empty without hit means): per cell the index of the nearest wall cell; per wall
  // cell its mean endpoint (world) and unit normal (zero where none could be fitted).
  std::vector<std::int32_t> m_nearestWall;
  std::vector<glm::dvec2> m_wallPoint, m_wallNormal;
  // The grid frame: world = origin * (cell units * resolution). Cached as 2D rotation + translation.
  double m_cos = 1.0, m_sin = 0.0, m_ox = 0.0, m_oy = 0.0;
};

}  // namespace bsvr::mapping
