#pragma once
// Measurements on triangle soups (3 vertices per triangle, metres): closedness, orientation,
// volume, centroid, bounds.
#include <Eigen/Core>

#include <string>

#include "core/gripper/mesh.h"

namespace xg {

struct Bounds {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(0), max = Eigen::Vector3d::Constant(0);
  Eigen::Vector3d extent() const { return max - min; }
};

// Axis-aligned bounds of the soup's vertices (zero box for an empty soup).
Bounds bounds(const TriangleSoup& soup);

// Signed volume (m^3) by the divergence theorem; positive for a closed outward-oriented mesh.
double signed_volume(const TriangleSoup& soup);

// Volume centroid (m) of a closed mesh (divergence theorem); undefined when the volume is zero.
Eigen::Vector3d volume_centroid(const TriangleSoup& soup);

// Checks that the soup is a closed, consistently oriented surface: vertices are welded when
// they coincide exactly; every undirected edge must be used by exactly two triangles, once in
// each direction. Returns "" when it is, else a description of the first problem found.
std::string closed_surface_problem(const TriangleSoup& soup);
inline bool is_closed_oriented(const TriangleSoup& soup) {
  return closed_surface_problem(soup).empty();
}

// True when every coordinate of every vertex is finite.
bool all_finite(const TriangleSoup& soup);

// The soup with every triangle's winding reversed.
TriangleSoup flipped(const TriangleSoup& soup);

// Appends b's triangles to a.
void append(TriangleSoup& a, const TriangleSoup& b);

}  // namespace xg
