#pragma once
// Helpers for the object tests: planar convex hulls and point-in-polygon checks, written
// independently of core/objects so the tests do not trust the code they test.
#include <Eigen/Core>

#include <algorithm>
#include <vector>

namespace xg::test {

// Convex hull of 2D points, counter-clockwise, collinear points dropped (Andrew's monotone chain).
inline std::vector<Eigen::Vector2d> hull_2d(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// Least signed distance of q from the edges of a counter-clockwise convex polygon (> 0 inside).
inline double inside_margin(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& q) {
  double m = 1e300;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
    const Eigen::Vector2d e = (b - a).normalized();
    m = std::min(m, e.x() * (q.y() - a.y()) - e.y() * (q.x() - a.x()));
  }
  return m;
}

}  // namespace xg::test
