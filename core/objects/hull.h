#pragma once
// 3D convex hulls (through libqhull_r, Debian's qhull) with coplanar facets merged into
// polygons, as needed for resting poses and for physics collision shapes. Units: metres.
#include <Eigen/Core>

#include <vector>

#include "core/gripper/mesh.h"

namespace xg {

struct HullFace {
  Eigen::Vector3d normal;                // outward unit normal
  double offset = 0;                     // plane: normal . x + offset = 0; > 0 outside
  std::vector<Eigen::Vector3d> polygon;  // hull vertices on the face, counter-clockwise seen
                                         // from outside (along -normal)
  double area_m2 = 0;
};

struct ConvexHull {
  std::vector<Eigen::Vector3d> vertices;  // distinct hull vertices
  std::vector<HullFace> faces;
  double volume_m3 = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // volume centroid, m

  // The hull as a closed outward triangle soup (each face fanned from its first vertex).
  TriangleSoup mesh() const;
  // Signed distance of p from the hull's boundary: max over faces of normal . p + offset
  // (negative inside, metres; exact for points inside, a lower bound outside).
  double signed_distance(const Eigen::Vector3d& p) const;
};

// Convex hull of `points` (duplicates allowed). Throws xg::Error "convex_hull: ..." when there
// are fewer than 4 distinct points, a point is not finite, or the points are (nearly) coplanar,
// i.e. the hull has no volume.
ConvexHull convex_hull(const std::vector<Eigen::Vector3d>& points);
// The hull of a soup's vertices.
ConvexHull convex_hull(const TriangleSoup& soup);

}  // namespace xg
