#include "PlanePolygons.h"

#include "bsvr/core/Segments.h"

#include <Eigen/Eigenvalues>
#include <glm/geometric.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vtkCellArray.h>
#include <vtkContourTriangulator.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace bsvr::mapping::detail {

PlaneFit fitPlane(const Moments& m) {
  PlaneFit fit;
  if (m.n <= 0.0) return fit;
  fit.mean = m.mean();
  const glm::dvec3& c = fit.mean;
  Eigen::Matrix3d cov;
  cov(0, 0) = m.xx / m.n - c.x * c.x;
  cov(0, 1) = cov(1, 0) = m.xy / m.n - c.x * c.y;
  cov(0, 2) = cov(2, 0) = m.xz / m.n - c.x * c.z;
  cov(1, 1) = m.yy / m.n - c.y * c.y;
  cov(1, 2) = cov(2, 1) = m.yz / m.n - c.y * c.z;
  cov(2, 2) = m.zz / m.n - c.z * c.z;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
  const Eigen::Vector3d e = solver.eigenvectors().col(0);
  fit.normal = glm::normalize(glm::dvec3(e.x(), e.y(), e.z()));
  fit.meanSquare = std::max(0.0, solver.eigenvalues()(0));
  fit.middle = std::max(0.0, solver.eigenvalues()(1));
  return fit;
}

double signedArea(const std::vector<glm::dvec2>& ring) {
  double a = 0.0;
  for (std::size_t i = 0, n = ring.size(); i < n; ++i) {
    const glm::dvec2& p = ring[i];
    const glm::dvec2& q = ring[(i + 1) % n];
    a += p.x * q.y - q.x * p.y;
  }
  return 0.5 * a;
}

namespace {

using core::segmentsIntersect;

// No two non-adjacent edges of the rings meet (within a ring or across rings).
bool ringsSimple(const std::vector<const std::vector<glm::dvec2>*>& rings) {
  struct Edge {
    glm::dvec2 a, b;
    int ring, index, count;
  };
  std::vector<Edge> edges;
  for (int r = 0; r < static_cast<int>(rings.size()); ++r) {
    const auto& ring = *rings[static_cast<std::size_t>(r)];
    const int n = static_cast<int>(ring.size());
    if (n < 3) return false;
    for (int i = 0; i < n; ++i) edges.push_back({ring[static_cast<std::size_t>(i)], ring[static_cast<std::size_t>((i + 1) % n)], r, i, n});
  }
  // Sweep on x so that long floor outlines with many holes stay near-linear.
  std::vector<std::size_t> order(edges.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto lo = [&](std::size_t i) { return std::min(edges[i].a.x, edges[i].b.x); };
  auto hi = [&](std::size_t i) { return std::max(edges[i].a.x, edges[i].b.x); };
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return lo(x) < lo(y); });
  for (std::size_t oi = 0; oi < order.size(); ++oi) {
    const Edge& e = edges[order[oi]];
    for (std::size_t oj = oi + 1; oj < order.size() && lo(order[oj]) <= hi(order[oi]) + 1e-12; ++oj) {
      const Edge& f = edges[order[oj]];
      if (e.ring == f.ring) {
        const int d = std::abs(e.index - f.index);
        if (d == 1 || d == e.count - 1) continue;  // neighbours share a vertex
      }
      if (segmentsIntersect(e.a, e.b, f.a, f.b)) return false;
    }
  }
  return true;
}

bool pointInRing(const glm::dvec2& p, const std::vector<glm::dvec2>& ring) {
  bool inside = false;
  for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    const glm::dvec2& a = ring[i];
    const glm::dvec2& b = ring[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) inside = !inside;
  }
  return inside;
}

// Moves every edge of the ring h to its right (miter joins, clamped at sharp corners). With the
// material on the left of every ring (outer counter-clockwise, holes clockwise) this grows the
// material by h, which undoes the half cell that pixel-centre contours lose.
std::vector<glm::dvec2> offsetRight(const std::vector<glm::dvec2>& ring, double h) {
  const std::size_t n = ring.size();
  std::vector<glm::dvec2> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec2& p = ring[(i + n - 1) % n];
    const glm::dvec2& c = ring[i];
    const glm::dvec2& q = ring[(i + 1) % n];
    glm::dvec2 e1 = c - p, e2 = q - c;
    const double l1 = glm::length(e1), l2 = glm::length(e2);
    if (l1 < 1e-12 || l2 < 1e-12) {
      out[i] = c;
      continue;
    }
    const glm::dvec2 r1(e1.y / l1, -e1.x / l1), r2(e2.y / l2, -e2.x / l2);
    const double denom = 1.0 + glm::dot(r1, r2);
    glm::dvec2 m = denom > 0.25 ? (r1 + r2) / denom : (r1 + r2) * 2.0;  // miter, clamped to ~2.8 h
    if (glm::length(m) > 3.0) m = glm::normalize(m) * 3.0;
    out[i] = c + h * m;
  }
  return out;
}

// Ring in plane coordinates from a pixel contour: pixel centres, simplified, oriented (material on
// the left), offset back to the pixel edges.
std::vector<glm::dvec2> ringFromContour(const std::vector<cv::Point>& contour, double epsilonPx, bool hole,
                                        double s0, double t0, double cell) {
  std::vector<cv::Point> simple;
  if (epsilonPx > 0.0)
    cv::approxPolyDP(contour, simple, epsilonPx, true);
  else
    simple = contour;
  std::vector<glm::dvec2> ring;
  ring.reserve(simple.size());
  for (const cv::Point& p : simple) ring.emplace_back(s0 + (p.x + 0.5) * cell, t0 + (p.y + 0.5) * cell);
  const double a = signedArea(ring);
  if ((a < 0.0) != hole) std::reverse(ring.begin(), ring.end());
  return offsetRight(ring, 0.5 * cell);
}

// Fills empty texels (weight 0) from the nearest filled ones by pull-push over a mip pyramid.
void pullPush(std::vector<glm::vec4>& level, int w, int h) {
  if (w <= 1 && h <= 1) return;
  const int w2 = (w + 1) / 2, h2 = (h + 1) / 2;
  std::vector<glm::vec4> coarse(static_cast<std::size_t>(w2) * h2, glm::vec4(0.0f));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const glm::vec4& t = level[static_cast<std::size_t>(y) * w + x];
      if (t.w > 0.0f) coarse[static_cast<std::size_t>(y / 2) * w2 + x / 2] += glm::vec4(glm::vec3(t) / t.w, 1.0f);
    }
  pullPush(coarse, w2, h2);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      glm::vec4& t = level[static_cast<std::size_t>(y) * w + x];
      if (t.w <= 0.0f) t = coarse[static_cast<std::size_t>(y / 2) * w2 + x / 2];
    }
}

struct Piece {
  Polygon2 polygon;
  int label = 0;  // connected-component label in the raster
  double smin = 0, smax = 0, tmin = 0, tmax = 0;
};

bool triangulate(const Polygon2& poly, std::vector<std::uint32_t>& triangles) {
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> lines;
  auto addRing = [&](const std::vector<glm::dvec2>& ring) {
    const vtkIdType first = points->GetNumberOfPoints();
    const vtkIdType n = static_cast<vtkIdType>(ring.size());
    for (const glm::dvec2& p : ring) points->InsertNextPoint(p.x, p.y, 0.0);
    for (vtkIdType i = 0; i < n; ++i) {
      const vtkIdType seg[2] = {first + i, first + (i + 1) % n};
      lines->InsertNextCell(2, seg);
    }
  };
  addRing(poly.outer);
  for (const auto& hole : poly.holes) addRing(hole);
  vtkNew<vtkPolyData> data;
  data->SetPoints(points);
  data->SetLines(lines);
  vtkNew<vtkCellArray> polys;
  const double normal[3] = {0.0, 0.0, 1.0};
  const int ok = vtkContourTriangulator::TriangulateContours(data, 0, lines->GetNumberOfCells(), polys, normal);
  vtkNew<vtkIdList> ids;
  polys->InitTraversal();
  while (polys->GetNextCell(ids)) {
    if (ids->GetNumberOfIds() != 3) continue;
    const glm::dvec2 a(points->GetPoint(ids->GetId(0))[0], points->GetPoint(ids->GetId(0))[1]);
    const glm::dvec2 b(points->GetPoint(ids->GetId(1))[0], points->GetPoint(ids->GetId(1))[1]);
    const glm::dvec2 c(points->GetPoint(ids->GetId(2))[0], points->GetPoint(ids->GetId(2))[1]);
    const double cross = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (std::abs(cross) < 1e-14) continue;  // degenerate sliver
    triangles.push_back(static_cast<std::uint32_t>(ids->GetId(0)));
    if (cross > 0) {
      triangles.push_back(static_cast<std::uint32_t>(ids->GetId(1)));
      triangles.push_back(static_cast<std::uint32_t>(ids->GetId(2)));
    } else {
      triangles.push_back(static_cast<std::uint32_t>(ids->GetId(2)));
      triangles.push_back(static_cast<std::uint32_t>(ids->GetId(1)));
    }
  }
  return ok != 0;
}

}  // namespace

bool buildPlanePolygons(const core::PointCloud& cloud, const std::vector<std::uint32_t>& indices,
                        const PolygonOptions& options, PolygonPlane& plane) {
  const glm::dvec3 origin = plane.origin, u = plane.u, v = plane.v, n = plane.normal();
  const std::size_t count = indices.size();
  std::vector<glm::dvec2> st(count);
  double smin = 1e300, smax = -1e300, tmin = 1e300, tmax = -1e300;
  for (std::size_t i = 0; i < count; ++i) {
    const glm::dvec3 d = glm::dvec3(cloud.positions[indices[i]]) - origin;
    st[i] = {glm::dot(d, u), glm::dot(d, v)};
    smin = std::min(smin, st[i].x); smax = std::max(smax, st[i].x);
    tmin = std::min(tmin, st[i].y); tmax = std::max(tmax, st[i].y);
  }
  // Raster cell: the asked size unless the plane would need more than 8192 cells a side.
  const double extent = std::max(smax - smin, tmax - tmin);
  const double cell = std::max(options.cellSize, extent / 8000.0);
  const int pad = 2 + static_cast<int>(std::ceil(options.closeRadius / cell));
  const double s0 = smin - pad * cell, t0 = tmin - pad * cell;
  const int W = static_cast<int>(std::ceil((smax - s0) / cell)) + pad + 1;
  const int H = static_cast<int>(std::ceil((tmax - t0) / cell)) + pad + 1;
  cv::Mat mask(H, W, CV_8U, cv::Scalar(0));
  std::vector<int> pixelOf(count);
  for (std::size_t i = 0; i < count; ++i) {
    const int x = std::clamp(static_cast<int>((st[i].x - s0) / cell), 0, W - 1);
    const int y = std::clamp(static_cast<int>((st[i].y - t0) / cell), 0, H - 1);
    mask.at<std::uint8_t>(y, x) = 255;
    pixelOf[i] = y * W + x;
  }
  const int r = static_cast<int>(std::lround(options.closeRadius / cell));
  if (r > 0) {
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, kernel);
  }
  cv::Mat labels;
  cv::connectedComponents(mask, labels, 8, CV_32S);

  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  cv::findContours(mask, contours, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
  const double cellArea = cell * cell;
  const double eps = options.simplifyTolerance / cell;
  std::vector<Piece> pieces;
  for (int i = 0; i >= 0 && i < static_cast<int>(contours.size()); i = hierarchy[static_cast<std::size_t>(i)][0]) {
    // RETR_CCOMP: the top level links outer boundaries through "next"; their children are holes.
    const auto& outerC = contours[static_cast<std::size_t>(i)];
    if (hierarchy[static_cast<std::size_t>(i)][3] >= 0) continue;
    if (std::abs(cv::contourArea(outerC)) * cellArea < options.minPieceArea) continue;
    std::vector<int> holeIds;
    for (int h = hierarchy[static_cast<std::size_t>(i)][2]; h >= 0; h = hierarchy[static_cast<std::size_t>(h)][0])
      if (std::abs(cv::contourArea(contours[static_cast<std::size_t>(h)])) * cellArea >= options.minHoleArea)
        holeIds.push_back(h);
    // Simplify; if that breaks validity (thin parts), retry finer, then with the raw pixel rings.
    Piece piece;
    bool valid = false;
    for (double e : {eps, 0.5 * eps, 0.0}) {
      Polygon2 poly;
      poly.outer = ringFromContour(outerC, e, false, s0, t0, cell);
      bool ok = poly.outer.size() >= 3 && signedArea(poly.outer) > 0.0;
      for (int h : holeIds) {
        auto ring = ringFromContour(contours[static_cast<std::size_t>(h)], e, true, s0, t0, cell);
        if (ring.size() < 3 || signedArea(ring) >= 0.0) continue;  // collapsed by the simplification
        poly.holes.push_back(std::move(ring));
      }
      std::vector<const std::vector<glm::dvec2>*> rings{&poly.outer};
      for (const auto& h : poly.holes) {
        rings.push_back(&h);
        if (!pointInRing(h[0], poly.outer)) ok = false;
      }
      if (ok && ringsSimple(rings)) {
        piece.polygon = std::move(poly);
        valid = true;
        break;
      }
    }
    if (!valid) continue;
    piece.label = labels.at<int>(outerC[0].y, outerC[0].x);
    piece.smin = piece.tmin = 1e300;
    piece.smax = piece.tmax = -1e300;
    for (const glm::dvec2& p : piece.polygon.outer) {
      piece.smin = std::min(piece.smin, p.x); piece.smax = std::max(piece.smax, p.x);
      piece.tmin = std::min(piece.tmin, p.y); piece.tmax = std::max(piece.tmax, p.y);
    }
    pieces.push_back(std::move(piece));
  }
  if (pieces.empty()) return false;

  // Inliers per piece (by raster label), for the colours.
  std::vector<int> pieceOfLabel;
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const int l = pieces[k].label;
    if (l >= static_cast<int>(pieceOfLabel.size())) pieceOfLabel.resize(static_cast<std::size_t>(l) + 1, -1);
    pieceOfLabel[static_cast<std::size_t>(l)] = static_cast<int>(k);
  }
  const int* labelData = labels.ptr<int>(0);
  auto pieceOf = [&](std::size_t i) {
    const int l = labelData[pixelOf[i]];
    return l < static_cast<int>(pieceOfLabel.size()) ? pieceOfLabel[static_cast<std::size_t>(l)] : -1;
  };

  core::Mesh& mesh = plane.mesh;
  mesh = {};
  mesh.name = plane.name;
  plane.polygons.clear();
  plane.area = 0.0;
  const bool colours = cloud.hasColors();
  const glm::vec3 nf(n);
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    Piece& piece = pieces[k];
    std::vector<glm::dvec2> pts = piece.polygon.outer;
    for (const auto& h : piece.polygon.holes) pts.insert(pts.end(), h.begin(), h.end());
    std::vector<std::uint32_t> tri;
    triangulate(piece.polygon, tri);
    if (tri.empty()) continue;
    const auto base = static_cast<std::uint32_t>(mesh.positions.size());
    core::Submesh sub;
    sub.firstIndex = static_cast<std::uint32_t>(mesh.indices.size());
    sub.indexCount = static_cast<std::uint32_t>(tri.size());
    sub.material = static_cast<int>(mesh.materials.size());
    for (std::uint32_t t : tri) mesh.indices.push_back(base + t);
    mesh.submeshes.push_back(sub);

    core::Material material;
    material.name = plane.name + "_" + std::to_string(k);
    material.doubleSided = true;
    glm::dvec3 meanColour(0.0);
    double colourCount = 0.0;
    // Texture over the piece's bounds: one texel per texelSize, coarser when it would exceed the cap.
    const double ext = std::max(piece.smax - piece.smin, piece.tmax - piece.tmin);
    const double texel = std::max(options.texelSize, ext / std::max(1, options.maxTextureSize - 1));
    const int tw = std::max(1, static_cast<int>(std::ceil((piece.smax - piece.smin) / texel)));
    const int th = std::max(1, static_cast<int>(std::ceil((piece.tmax - piece.tmin) / texel)));
    const bool bake = colours && options.texture;
    std::vector<glm::vec4> acc;
    if (bake) acc.assign(static_cast<std::size_t>(tw) * th, glm::vec4(0.0f));
    if (colours) {
      for (std::size_t i = 0; i < count; ++i) {
        if (pieceOf(i) != static_cast<int>(k)) continue;
        const glm::u8vec3 c = cloud.colors[indices[i]];
        meanColour += glm::dvec3(c);
        colourCount += 1.0;
        if (!bake) continue;
        const int x = std::clamp(static_cast<int>((st[i].x - piece.smin) / texel), 0, tw - 1);
        const int y = std::clamp(static_cast<int>((piece.tmax - st[i].y) / texel), 0, th - 1);  // row 0 = top
        acc[static_cast<std::size_t>(y) * tw + x] += glm::vec4(glm::vec3(c), 1.0f);
      }
    }
    if (colourCount > 0.0) meanColour /= colourCount;
    if (bake && colourCount > 0.0) {
      pullPush(acc, tw, th);
      core::Texture texture;
      texture.name = material.name;
      texture.image = core::ImageU8(tw, th, 3);
      for (std::size_t t = 0; t < acc.size(); ++t) {
        const glm::vec3 c = acc[t].w > 0.0f ? glm::vec3(acc[t]) / acc[t].w : glm::vec3(meanColour);
        for (int ch = 0; ch < 3; ++ch)
          texture.image.data[t * 3 + static_cast<std::size_t>(ch)] =
              static_cast<std::uint8_t>(std::clamp(std::lround(c[ch]), 0L, 255L));
      }
      material.baseColorTexture = static_cast<int>(mesh.textures.size());
      mesh.textures.push_back(std::move(texture));
    }
    mesh.materials.push_back(material);
    const double tws = tw * texel, ths = th * texel;
    for (const glm::dvec2& p : pts) {
      mesh.positions.push_back(glm::vec3(origin + p.x * u + p.y * v));
      mesh.normals.push_back(nf);
      if (bake) mesh.uvs.emplace_back(static_cast<float>((p.x - piece.smin) / tws),
                                      static_cast<float>((piece.tmax - p.y) / ths));
    }
    if (!bake) {
      const glm::u8vec4 c = colourCount > 0.0 ? glm::u8vec4(glm::u8vec3(glm::round(meanColour)), 255)
                                              : glm::u8vec4(180, 180, 180, 255);
      mesh.colors.insert(mesh.colors.end(), pts.size(), c);
    }
    plane.area += piece.polygon.area();
    plane.polygons.push_back(std::move(piece.polygon));
  }
  // A mesh mixes textured and untextured pieces only when some piece had no colours; keep the
  // attribute arrays one per vertex either way.
  if (!mesh.uvs.empty() && mesh.uvs.size() != mesh.positions.size()) mesh.uvs.resize(mesh.positions.size(), glm::vec2(0.0f));
  if (!mesh.colors.empty() && mesh.colors.size() != mesh.positions.size())
    mesh.colors.resize(mesh.positions.size(), glm::u8vec4(255));
  return !plane.polygons.empty();
}

}  // namespace bsvr::mapping::detail
