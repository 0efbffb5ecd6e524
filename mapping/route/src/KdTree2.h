// mapping/route (private): a 2D k-d tree over points (nanoflann), for nearest-wall and node queries.
#pragma once
#include <glm/vec2.hpp>
#include <nanoflann.hpp>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace bsvr::mapping::detail {

class KdTree2 {
 public:
  explicit KdTree2(std::vector<glm::dvec2> points) : m_cloud{std::move(points)} {
    m_index = std::make_unique<Index>(2, m_cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  }
  std::size_t size() const { return m_cloud.pts.size(); }
  const glm::dvec2& point(std::size_t i) const { return m_cloud.pts[i]; }

  // Index of the nearest point and its squared distance; size() must be > 0.
  std::pair<std::uint32_t, double> nearest(const glm::dvec2& q) const {
    std::uint32_t idx = 0;
    double d2 = 0.0;
    const double qp[2] = {q.x, q.y};
    m_index->knnSearch(qp, 1, &idx, &d2);
    return {idx, d2};
  }
  // All points within `radius` (not squared), unsorted.
  void within(const glm::dvec2& q, double radius, std::vector<std::pair<std::uint32_t, double>>& out) const {
    out.clear();
    const double qp[2] = {q.x, q.y};
    nanoflann::SearchParams params;
    params.sorted = false;
    m_index->radiusSearch(qp, radius * radius, out, params);
  }

 private:
  struct Cloud {
    std::vector<glm::dvec2> pts;
    std::size_t kdtree_get_point_count() const { return pts.size(); }
    double kdtree_get_pt(std::size_t i, std::size_t d) const { return d == 0 ? pts[i].x : pts[i].y; }
    template <class BBox>
    bool kdtree_get_bbox(BBox&) const { return false; }
  };
  using Index = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 2, std::uint32_t>;
  Cloud m_cloud;
  std::unique_ptr<Index> m_index;
};

}  // namespace bsvr::mapping::detail
