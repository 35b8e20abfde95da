#pragma once
// The support plane (table) under the objects: a RANSAC fit (PCL SACSegmentation, plane model)
// refined by least squares on its inliers, and the world frame it defines.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <cstddef>
#include <string>

#include "core/cloud/point_cloud.h"

namespace xg {

struct PlaneFitOptions {
  double distance_threshold_m = 0.004;  // RANSAC inlier band: |distance to plane| <= this
  int max_iterations = 1000;            // RANSAC iterations
  size_t max_ransac_points = 60000;     // RANSAC samples a strided subset of at most this many
                                        // finite points; inliers are counted on all of them
  size_t min_inliers = 200;             // fewer inliers than this: "no plane"
  double min_inlier_fraction = 0.05;    // or fewer than this fraction of the finite points
  // Orientation prior (none when `axis` is zero): RANSAC considers only planes whose normal lies
  // within max_axis_angle_rad of ±axis (PCL's perpendicular-plane model), and the normal is
  // returned oriented along +axis (n·axis > 0) instead of towards the cloud's origin. The
  // least-squares refinement on the inliers is free, so the refined normal may leave the cone
  // (a tilted plane cut by a level one refines to the tilted plane): callers check the angle.
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  double max_axis_angle_rad = 15.0 * M_PI / 180.0;
};

// Plane n·p + d = 0 in the cloud's frame, |n| = 1, oriented so that the cloud's origin (the sensor,
// for camera-frame clouds) lies on the positive side: n points towards the camera, d >= 0 (with
// PlaneFitOptions::axis set: n·axis > 0 and d of either sign).
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double d = 0;              // metres
  size_t inliers = 0;        // finite points within distance_threshold_m (whole cloud)
  size_t finite_points = 0;  // finite points in the cloud the plane was fitted to
  double rms_m = 0;          // RMS distance of the inliers to the refined plane
  // Signed distance (metres) of p: > 0 on the camera side.
  double distance(const Eigen::Vector3d& p) const { return normal.dot(p) + d; }
  // (a, b, c, d) with (a, b, c) = normal.
  Eigen::Vector4d coefficients() const { return {normal.x(), normal.y(), normal.z(), d}; }
};

// Fits the dominant plane of `cloud` (NaN points ignored; with options.axis, the dominant plane
// among those near-perpendicular to it). Deterministic (PCL's fixed RANSAC seed). Throws
// xg::Error "fit_support_plane: no plane ..." with the counts when the cloud has fewer than 3
// finite points or the best plane has too few inliers, or for bad options.
Plane fit_support_plane(const PointCloud& cloud, const PlaneFitOptions& options = {});

// The world (table) frame defined by a plane fitted in the camera frame, as world_from_camera:
// world z = 0 is the plane, +z is the plane normal towards the camera; world x is the camera x axis
// projected onto the plane (the camera y axis if x is nearly normal to the plane), y = z × x. The
// origin is where the optical axis meets the plane, or the foot of the camera on the plane when the
// axis meets it at less than 10 degrees or behind the camera. For a camera looking straight down
// the scene then looks like the camera image (image up = world +y). Throws xg::Error when the plane
// passes through the camera (d ~ 0) or its normal is not unit length.
Eigen::Isometry3d world_from_plane(const Plane& plane_in_camera);

}  // namespace xg
