#pragma once
// Stable resting poses of an object on a horizontal table (z = 0, z up). An object rests on a
// face of its convex hull; the rest is stable when the centre of mass projects into that face
// at least `margin_m` from every edge. Poses map the object frame to the world frame; the centre
// of mass ends up at x = y = 0 and the lowest point at z = 0.
#include <Eigen/Geometry>

#include <random>
#include <vector>

#include "core/objects/hull.h"
#include "core/objects/object.h"

namespace xg {

struct StabilityOptions {
  double margin_m = 0.0005;  // least distance of the com's projection from a face edge, metres
};

struct RestFace {
  int hull_face = -1;         // index into RestPoses::hull.faces
  double edge_margin_m = 0;   // distance of the com's projection from the nearest face edge
  double solid_angle_sr = 0;  // solid angle of the face seen from the com, steradians
  double probability = 0;     // chance of landing on this face (see compute_rest_poses)
};

struct RestPoses {
  ConvexHull hull;                                // of all part vertices, object frame
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  // object.com
  std::vector<RestFace> stable;                   // never empty
  bool used_fallback = false;  // no face met the margin: `stable` holds the faces the com
                               // projects into at all (or, failing that, the best one)
};

// The hull, the stable faces and their probabilities: each stable face is weighted by the
// solid angle it subtends at the centre of mass (the quasi-static landing heuristic: an object
// dropped in a random orientation first touches the face its downward direction passes through),
// normalised over the stable faces.
RestPoses compute_rest_poses(const Object& object, const StabilityOptions& options = {});

// The pose that rests the object on hull face `hull_face` (its outward normal pointing down),
// turned by `yaw_rad` about the world z axis, com at x = y = 0, lowest point at z = 0.
Eigen::Isometry3d rest_pose_on_face(const RestPoses& poses, int hull_face, double yaw_rad);

// A random stable pose: a stable face drawn by probability, a yaw uniform in [0, 2 pi).
Eigen::Isometry3d random_rest_pose(const RestPoses& poses, std::mt19937_64& rng);
// As above, computing the rest poses first (call compute_rest_poses once for many draws).
Eigen::Isometry3d random_rest_pose(const Object& object, std::mt19937_64& rng);

// The object on its natural base (its own frame's z = 0) turned by `yaw_rad` about z, com at
// x = y = 0; with an rng, a yaw uniform in [0, 2 pi).
Eigen::Isometry3d rest_on_natural_base(const Object& object, double yaw_rad);
Eigen::Isometry3d rest_on_natural_base(const Object& object, std::mt19937_64& rng);

}  // namespace xg
