#pragma once
// Convex primitive parts of procedural objects. Every part is a closed, consistently oriented
// triangle mesh (counter-clockwise seen from outside, so the signed volume is positive), in the
// object frame, together with the analytic shape it approximates, so physics can use either the
// native primitive (MuJoCo-style sizes below) or the very mesh. Units: metres.
//
// Tessellation is fixed (kRoundSegments around every round part) and deterministic. Round parts
// are tessellated so that a flat facet (not an edge or a vertex) faces each of the part's +-x and
// +-y directions (cylinder, frustum, capsule: around the part z axis) or +-y and +-z (sphere,
// ellipsoid: poles on the part x axis, an odd number of bands so one straddles the equator). A
// part laid on its side by one of the exact quarter turns below therefore rests on a face.
#include <Eigen/Geometry>

#include <string>
#include <vector>

#include "core/gripper/mesh.h"

namespace xg {

inline constexpr int kRoundSegments = 32;  // facets around a cylinder, capsule or sphere
inline constexpr int kSphereBands = 15;  // latitude bands of a sphere (odd: a band at the equator)
inline constexpr int kCapsuleCapBands = 8;  // latitude bands of each capsule hemisphere

enum class PartShape {
  Box,         // size = half extents (x, y, z) in the part frame
  Cylinder,    // size = (radius, half height, 0); axis = part z
  Sphere,      // size = (radius, 0, 0)
  Capsule,     // size = (radius, half length of the straight segment, 0); axis = part z
  Ellipsoid,   // size = semi-axes (x, y, z)
  ConvexMesh,  // convex prism or frustum: the mesh is the shape; size = half extents of its box
  Mesh,        // user mesh, not necessarily convex: the mesh is the shape; size as ConvexMesh
};

// Lower-case name of a shape ("box", "convex_mesh", ...).
std::string shape_name(PartShape shape);

struct Part {
  PartShape shape = PartShape::Box;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // part frame -> object frame
  Eigen::Vector3d size = Eigen::Vector3d::Zero();          // see PartShape, metres
  TriangleSoup mesh;                                       // closed, outward, object frame
  bool convex = true;                                      // false only for user meshes
};

// Exact quarter turns (entries 0 and +-1 only, so no rounding noise in the rotated vertices).
Eigen::Matrix3d quarter_turn_y();  // part z -> object +x, part x -> object -z
Eigen::Matrix3d quarter_turn_x();  // part z -> object -y, part y -> object +z

// A box with half extents `half` (metres), centred at the part origin.
Part make_box(const Eigen::Vector3d& half, const Eigen::Isometry3d& pose);
// A box spanning the axis-aligned object-frame corners lo..hi (metres); lo < hi componentwise.
Part make_box_between(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);
// A cylinder of `radius` and half height `half_height` along part z, centred at the part origin.
Part make_cylinder(double radius, double half_height, const Eigen::Isometry3d& pose);
// A frustum (truncated cone) along part z from z = -half_height (radius r_bottom) to
// +half_height (radius r_top); a ConvexMesh part.
Part make_frustum(double r_bottom, double r_top, double half_height, const Eigen::Isometry3d& pose);
// A sphere of `radius` centred at the part origin.
Part make_sphere(double radius, const Eigen::Isometry3d& pose);
// An ellipsoid with semi-axes (a, b, c) along part x, y, z, centred at the part origin.
Part make_ellipsoid(const Eigen::Vector3d& semi_axes, const Eigen::Isometry3d& pose);
// A capsule: segment of half length `half_length` along part z, swept by a ball of `radius`.
Part make_capsule(double radius, double half_length, const Eigen::Isometry3d& pose);
// A right prism: the convex polygon `polygon` (part xy, counter-clockwise, metres) extruded from
// z = -half_height to +half_height; a ConvexMesh part. Throws xg::Error when the polygon has
// fewer than 3 vertices or is not strictly convex and counter-clockwise.
Part make_prism(const std::vector<Eigen::Vector2d>& polygon, double half_height,
                const Eigen::Isometry3d& pose);

}  // namespace xg
