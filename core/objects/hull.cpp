#include "core/objects/hull.h"

// Eigen first: qhull's headers define short macros (qh, True, False ...).
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include "core/common/error.h"

namespace xg {

namespace {

using Eigen::Vector3d;

// Orders a convex face's vertices counter-clockwise seen from outside (along -normal).
void order_polygon(std::vector<Vector3d>& poly, const Vector3d& normal) {
  Vector3d c = Vector3d::Zero();
  for (const auto& p : poly) c += p;
  c /= static_cast<double>(poly.size());
  const Vector3d u = normal.unitOrthogonal(), w = normal.cross(u);
  std::vector<std::pair<double, Vector3d>> keyed;
  for (const auto& p : poly) keyed.emplace_back(std::atan2((p - c).dot(w), (p - c).dot(u)), p);
  std::sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first < b.first;
    return std::lexicographical_compare(a.second.data(), a.second.data() + 3, b.second.data(),
                                        b.second.data() + 3);
  });
  for (size_t i = 0; i < poly.size(); ++i) poly[i] = keyed[i].second;
}

// Captures qhull's error text in memory instead of stderr.
struct MemoryStream {
  char* buffer = nullptr;
  size_t size = 0;
  FILE* file = open_memstream(&buffer, &size);
  ~MemoryStream() {
    if (file) std::fclose(file);
    std::free(buffer);
  }
  std::string text() {
    if (file) std::fflush(file);
    std::string s = buffer ? std::string(buffer, size) : std::string();
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    auto nl = s.find('\n');  // first line is enough
    return nl == std::string::npos ? s : s.substr(0, nl);
  }
};

}  // namespace

TriangleSoup ConvexHull::mesh() const {
  TriangleSoup soup;
  for (const auto& f : faces)
    for (size_t i = 1; i + 1 < f.polygon.size(); ++i) {
      soup.vertices.push_back(f.polygon[0]);
      soup.vertices.push_back(f.polygon[i]);
      soup.vertices.push_back(f.polygon[i + 1]);
    }
  return soup;
}

double ConvexHull::signed_distance(const Vector3d& p) const {
  double d = -INFINITY;
  for (const auto& f : faces) d = std::max(d, f.normal.dot(p) + f.offset);
  return d;
}

ConvexHull convex_hull(const std::vector<Vector3d>& input) {
  std::vector<Vector3d> pts;
  pts.reserve(input.size());
  for (const auto& p : input) {
    if (!p.allFinite()) fail("convex_hull: point (", p.transpose(), ") is not finite");
    pts.push_back(p);
  }
  auto less = [](const Vector3d& a, const Vector3d& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  };
  std::sort(pts.begin(), pts.end(), less);
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 4) fail("convex_hull: ", pts.size(), " distinct points, need at least 4");

  std::vector<coordT> coords;
  coords.reserve(pts.size() * 3);
  for (const auto& p : pts) coords.insert(coords.end(), {p.x(), p.y(), p.z()});

  MemoryStream err;
  qhT qh_qh;
  qhT* qh = &qh_qh;
  qh_zero(qh, err.file);
  // Default merging (C-0 in 3-d) merges coplanar facets into polygons; no triangulation.
  char options[] = "qhull";
  const int code = qh_new_qhull(qh, 3, static_cast<int>(pts.size()), coords.data(), False, options,
                                nullptr, err.file);
  ConvexHull hull;
  std::string message;
  if (code == 0) {
    facetT* facet;
    vertexT* vertex;
    vertexT** vertexp;
    FORALLvertices hull.vertices.emplace_back(vertex->point[0], vertex->point[1], vertex->point[2]);
    FORALLfacets {
      HullFace f;
      f.normal = Vector3d(facet->normal[0], facet->normal[1], facet->normal[2]);
      f.offset = facet->offset;
      FOREACHvertex_(facet->vertices)
          f.polygon.emplace_back(vertex->point[0], vertex->point[1], vertex->point[2]);
      hull.faces.push_back(std::move(f));
    }
  } else {
    message = err.text();
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong, totlong;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (code != 0) {
    if (message.find("QH6154") != std::string::npos || message.find("flat") != std::string::npos ||
        message.find("QH6271") != std::string::npos)
      fail("convex_hull: the ", pts.size(), " points are coplanar (no volume)");
    fail("convex_hull: qhull failed on ", pts.size(), " points: ", message);
  }
  std::sort(hull.vertices.begin(), hull.vertices.end(), less);

  // Order each face, measure it, and the hull's volume and centroid (cones from an inside point).
  Vector3d inside = Vector3d::Zero();
  for (const auto& p : hull.vertices) inside += p;
  inside /= static_cast<double>(hull.vertices.size());
  double vol = 0;
  Vector3d moment = Vector3d::Zero();
  for (auto& f : hull.faces) {
    order_polygon(f.polygon, f.normal);
    Vector3d area2 = Vector3d::Zero();
    for (size_t i = 1; i + 1 < f.polygon.size(); ++i) {
      const Vector3d a = f.polygon[0] - inside, b = f.polygon[i] - inside,
                     c = f.polygon[i + 1] - inside;
      area2 += (f.polygon[i] - f.polygon[0]).cross(f.polygon[i + 1] - f.polygon[0]);
      const double v = a.dot(b.cross(c)) / 6.0;
      vol += v;
      moment += v * (a + b + c) / 4.0;
    }
    f.area_m2 = 0.5 * area2.norm();
  }
  // Deterministic face order independent of qhull's internal lists.
  std::sort(hull.faces.begin(), hull.faces.end(), [&](const HullFace& a, const HullFace& b) {
    return less(a.polygon.front(), b.polygon.front()) ||
           (a.polygon.front() == b.polygon.front() &&
            std::lexicographical_compare(a.normal.data(), a.normal.data() + 3, b.normal.data(),
                                         b.normal.data() + 3));
  });
  if (!(vol > 0)) fail("convex_hull: the ", pts.size(), " points enclose no volume");
  hull.volume_m3 = vol;
  hull.centroid = inside + moment / vol;
  return hull;
}

ConvexHull convex_hull(const TriangleSoup& soup) {
  return convex_hull(soup.vertices);
}

}  // namespace xg
