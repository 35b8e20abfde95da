#include "core/objects/mesh_ops.h"

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <map>
#include <sstream>

namespace xg {

namespace {

using Key = std::array<double, 3>;
Key key(const Eigen::Vector3d& p) {
  return {p.x(), p.y(), p.z()};
}

}  // namespace

Bounds bounds(const TriangleSoup& soup) {
  Bounds b;
  if (soup.vertices.empty()) return b;
  b.min = b.max = soup.vertices.front();
  for (const auto& p : soup.vertices) {
    b.min = b.min.cwiseMin(p);
    b.max = b.max.cwiseMax(p);
  }
  return b;
}

double signed_volume(const TriangleSoup& soup) {
  double v6 = 0;
  const auto& v = soup.vertices;
  for (size_t i = 0; i + 2 < v.size(); i += 3) v6 += v[i].dot(v[i + 1].cross(v[i + 2]));
  return v6 / 6.0;
}

Eigen::Vector3d volume_centroid(const TriangleSoup& soup) {
  // Relative to the first vertex, for accuracy far from the origin.
  const auto& v = soup.vertices;
  if (v.empty()) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d o = v.front();
  double v6 = 0;
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (size_t i = 0; i + 2 < v.size(); i += 3) {
    const Eigen::Vector3d a = v[i] - o, b = v[i + 1] - o, c = v[i + 2] - o;
    const double d = a.dot(b.cross(c));
    v6 += d;
    m += d * (a + b + c);  // tetra (o, a, b, c): centroid (a + b + c) / 4, volume d / 6
  }
  return o + m / (4.0 * v6);
}

std::string closed_surface_problem(const TriangleSoup& soup) {
  if (soup.vertices.empty()) return "no triangles";
  if (soup.vertices.size() % 3 != 0) return "vertex count is not a multiple of 3";
  if (!all_finite(soup)) return "a vertex is not finite";
  std::map<Key, int> ids;
  std::vector<int> idx(soup.vertices.size());
  for (size_t i = 0; i < soup.vertices.size(); ++i)
    idx[i] = ids.emplace(key(soup.vertices[i]), static_cast<int>(ids.size())).first->second;
  // Directed edge (a, b) -> count.
  std::map<std::pair<int, int>, int> directed;
  for (size_t t = 0; t < idx.size(); t += 3) {
    for (int k = 0; k < 3; ++k) {
      const int a = idx[t + k], b = idx[t + (k + 1) % 3];
      if (a == b) {
        std::ostringstream out;
        out << "triangle " << t / 3 << " is degenerate (repeated vertex)";
        return out.str();
      }
      ++directed[{a, b}];
    }
  }
  for (const auto& [e, n] : directed) {
    auto rev = directed.find({e.second, e.first});
    const int m = rev == directed.end() ? 0 : rev->second;
    if (n != 1 || m != 1) {
      std::ostringstream out;
      out << "edge (" << e.first << ", " << e.second << ") is used " << n
          << " time(s) in that direction and " << m << " time(s) reversed";
      return out.str();
    }
  }
  return "";
}

bool all_finite(const TriangleSoup& soup) {
  for (const auto& p : soup.vertices)
    if (!p.allFinite()) return false;
  return true;
}

TriangleSoup flipped(const TriangleSoup& soup) {
  TriangleSoup out = soup;
  for (size_t i = 0; i + 2 < out.vertices.size(); i += 3)
    std::swap(out.vertices[i + 1], out.vertices[i + 2]);
  return out;
}

void append(TriangleSoup& a, const TriangleSoup& b) {
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
}

}  // namespace xg
