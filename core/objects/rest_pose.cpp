#include "core/objects/rest_pose.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/common/error.h"
#include "core/objects/random.h"

namespace xg {

namespace {

using Eigen::Vector3d;

// Least signed distance of p's projection onto the face plane from the face's edges (> 0
// inside the polygon).
double edge_margin(const HullFace& f, const Vector3d& p) {
  const Vector3d q = p - (f.normal.dot(p) + f.offset) * f.normal;
  double m = INFINITY;
  const size_t n = f.polygon.size();
  for (size_t i = 0; i < n; ++i) {
    const Vector3d& a = f.polygon[i];
    const Vector3d& b = f.polygon[(i + 1) % n];
    const Vector3d e = b - a;
    const double len = e.norm();
    if (!(len > 0)) continue;
    // Counter-clockwise seen from outside: the interior is on the left, n x e.
    const Vector3d inward = f.normal.cross(e) / len;
    m = std::min(m, inward.dot(q - a));
  }
  return m;
}

// Solid angle (steradians) of a convex polygon seen from p (Van Oosterom & Strackee, fanned).
double solid_angle(const std::vector<Vector3d>& poly, const Vector3d& p) {
  double omega = 0;
  for (size_t i = 1; i + 1 < poly.size(); ++i) {
    const Vector3d a = poly[0] - p, b = poly[i] - p, c = poly[i + 1] - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = std::abs(a.dot(b.cross(c)));
    const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    omega += 2 * std::atan2(num, den);
  }
  return omega;
}

std::vector<Vector3d> all_vertices(const Object& object) {
  std::vector<Vector3d> v;
  for (const auto& p : object.parts)
    v.insert(v.end(), p.mesh.vertices.begin(), p.mesh.vertices.end());
  return v;
}

Eigen::Isometry3d place(const Eigen::Matrix3d& rotation, const Object* object,
                        const std::vector<Vector3d>* hull_vertices, const Vector3d& com) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = rotation;
  double zmin = INFINITY;
  if (hull_vertices) {
    for (const auto& v : *hull_vertices) zmin = std::min(zmin, (rotation * v).z());
  } else {
    for (const auto& p : object->parts)
      for (const auto& v : p.mesh.vertices) zmin = std::min(zmin, (rotation * v).z());
  }
  const Vector3d c = rotation * com;
  pose.translation() = Vector3d(-c.x(), -c.y(), -zmin);
  return pose;
}

Eigen::Matrix3d yaw(double yaw_rad) {
  return Eigen::AngleAxisd(yaw_rad, Vector3d::UnitZ()).toRotationMatrix();
}

}  // namespace

RestPoses compute_rest_poses(const Object& object, const StabilityOptions& options) {
  if (object.parts.empty()) fail("compute_rest_poses: object '", object.name, "' has no parts");
  if (!(options.margin_m >= 0))
    fail("compute_rest_poses: margin_m ", options.margin_m, " is negative");
  RestPoses rp;
  rp.hull = convex_hull(all_vertices(object));
  rp.com = object.com;
  if (!(rp.hull.signed_distance(rp.com) < 0))
    fail("compute_rest_poses: the centre of mass of '", object.name, "' is not inside its hull");
  std::vector<RestFace> candidates;
  for (size_t i = 0; i < rp.hull.faces.size(); ++i) {
    RestFace f;
    f.hull_face = static_cast<int>(i);
    f.edge_margin_m = edge_margin(rp.hull.faces[i], rp.com);
    f.solid_angle_sr = solid_angle(rp.hull.faces[i].polygon, rp.com);
    candidates.push_back(f);
  }
  for (const auto& f : candidates)
    if (f.edge_margin_m >= options.margin_m) rp.stable.push_back(f);
  if (rp.stable.empty()) {
    rp.used_fallback = true;
    for (const auto& f : candidates)
      if (f.edge_margin_m >= 0) rp.stable.push_back(f);
  }
  if (rp.stable.empty())
    rp.stable.push_back(*std::max_element(
        candidates.begin(), candidates.end(),
        [](const RestFace& a, const RestFace& b) { return a.edge_margin_m < b.edge_margin_m; }));
  double total = 0;
  for (const auto& f : rp.stable) total += f.solid_angle_sr;
  for (auto& f : rp.stable)
    f.probability = total > 0 ? f.solid_angle_sr / total : 1.0 / rp.stable.size();
  return rp;
}

Eigen::Isometry3d rest_pose_on_face(const RestPoses& poses, int hull_face, double yaw_rad) {
  if (hull_face < 0 || hull_face >= static_cast<int>(poses.hull.faces.size()))
    fail("rest_pose_on_face: face ", hull_face, " is not in [0, ", poses.hull.faces.size(), ")");
  const Vector3d n = poses.hull.faces[static_cast<size_t>(hull_face)].normal;
  const Eigen::Matrix3d down =
      Eigen::Quaterniond::FromTwoVectors(n, -Vector3d::UnitZ()).toRotationMatrix();
  return place(yaw(yaw_rad) * down, nullptr, &poses.hull.vertices, poses.com);
}

Eigen::Isometry3d random_rest_pose(const RestPoses& poses, std::mt19937_64& rng) {
  if (poses.stable.empty()) fail("random_rest_pose: no stable faces");
  const double u = uniform(rng, 0, 1);
  const double yaw_rad = uniform(rng, 0, 2 * std::numbers::pi);
  double acc = 0;
  const RestFace* chosen = &poses.stable.back();
  for (const auto& f : poses.stable) {
    acc += f.probability;
    if (u < acc) {
      chosen = &f;
      break;
    }
  }
  return rest_pose_on_face(poses, chosen->hull_face, yaw_rad);
}

Eigen::Isometry3d random_rest_pose(const Object& object, std::mt19937_64& rng) {
  return random_rest_pose(compute_rest_poses(object), rng);
}

Eigen::Isometry3d rest_on_natural_base(const Object& object, double yaw_rad) {
  return place(yaw(yaw_rad), &object, nullptr, object.com);
}

Eigen::Isometry3d rest_on_natural_base(const Object& object, std::mt19937_64& rng) {
  return rest_on_natural_base(object, uniform(rng, 0, 2 * std::numbers::pi));
}

}  // namespace xg
