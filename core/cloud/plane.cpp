#include "core/cloud/plane.h"
#include "core/cloud/pcl_api.h"

#include <pcl/console/print.h>
#include <Eigen/Eigenvalues>

#include <cmath>

#include "core/cloud/pcl_seg_headers.h"
#include "core/common/error.h"

namespace xg::pcl_impl {

namespace {

bool finite3(const Eigen::Vector3f& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

// Least-squares plane through the points within `band` of `plane`; returns false when fewer than
// three points qualify.
bool refine(const std::vector<Eigen::Vector3d>& pts, double band, Plane& plane) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  size_t n = 0;
  for (const auto& p : pts)
    if (std::abs(plane.distance(p)) <= band) {
      sum += p;
      ++n;
    }
  if (n < 3) return false;
  const Eigen::Vector3d mean = sum / double(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts)
    if (std::abs(plane.distance(p)) <= band) {
      const Eigen::Vector3d q = p - mean;
      cov += q * q.transpose();
    }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d normal = eig.eigenvectors().col(0);
  if (normal.dot(plane.normal) < 0) normal = -normal;
  plane.normal = normal.normalized();
  plane.d = -plane.normal.dot(mean);
  return true;
}

}  // namespace

Plane fit_support_plane(const PointCloud& cloud, const PlaneFitOptions& options) {
  const std::string what = "fit_support_plane";
  if (!(options.distance_threshold_m > 0) || options.max_iterations < 1)
    fail(what, ": distance_threshold_m must be > 0 and max_iterations >= 1, got ",
         options.distance_threshold_m, " and ", options.max_iterations);
  const double axis_norm = options.axis.norm();
  const bool constrained = axis_norm > 0;
  if (!std::isfinite(axis_norm))
    fail(what, ": the axis must be finite, got (", options.axis.x(), ", ", options.axis.y(), ", ",
         options.axis.z(), ")");
  if (constrained && !(options.max_axis_angle_rad > 0 && options.max_axis_angle_rad < M_PI / 2))
    fail(what, ": max_axis_angle must be in (0, 90) degrees, got ",
         options.max_axis_angle_rad * 180 / M_PI);
  const Eigen::Vector3d axis =
      constrained ? Eigen::Vector3d(options.axis / axis_norm) : Eigen::Vector3d::UnitZ();
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(cloud.size());
  for (const auto& p : cloud.points)
    if (finite3(p)) pts.push_back(p.cast<double>());
  if (pts.size() < 3) fail(what, ": no plane: the cloud has ", pts.size(), " finite points");

  const size_t cap = std::max<size_t>(options.max_ransac_points, 3);
  const size_t stride = (pts.size() + cap - 1) / cap;
  auto sample = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  sample->reserve(pts.size() / stride + 1);
  for (size_t i = 0; i < pts.size(); i += stride)
    sample->push_back(pcl::PointXYZ(float(pts[i].x()), float(pts[i].y()), float(pts[i].z())));

  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  if (constrained) {
    // The normal within the cone about ±axis.
    seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
    seg.setAxis(axis.cast<float>());
    seg.setEpsAngle(options.max_axis_angle_rad);
  } else {
    seg.setModelType(pcl::SACMODEL_PLANE);
  }
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(options.distance_threshold_m);
  seg.setMaxIterations(options.max_iterations);
  seg.setInputCloud(sample);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coeffs;
  {
    // "No plane" is reported by the message below, not by PCL's own console lines.
    const pcl::console::VERBOSITY_LEVEL level = pcl::console::getVerbosityLevel();
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    seg.segment(inliers, coeffs);
    pcl::console::setVerbosityLevel(level);
  }
  if (coeffs.values.size() != 4 || inliers.indices.size() < 3)
    fail(what, ": no plane found among ", pts.size(), " finite points");

  Plane plane;
  Eigen::Vector3d n(coeffs.values[0], coeffs.values[1], coeffs.values[2]);
  const double norm = n.norm();
  if (!(norm > 0) || !std::isfinite(norm)) fail(what, ": no plane: RANSAC returned a zero normal");
  plane.normal = n / norm;
  plane.d = coeffs.values[3] / norm;
  // Least-squares refinement on all finite points (the RANSAC ran on a subset).
  for (int iter = 0; iter < 3; ++iter)
    if (!refine(pts, options.distance_threshold_m, plane)) break;

  plane.finite_points = pts.size();
  double sq = 0;
  for (const auto& p : pts) {
    const double e = plane.distance(p);
    if (std::abs(e) <= options.distance_threshold_m) {
      ++plane.inliers;
      sq += e * e;
    }
  }
  plane.rms_m = plane.inliers ? std::sqrt(sq / double(plane.inliers)) : 0;
  const size_t need = std::max<size_t>(
      options.min_inliers, size_t(std::ceil(options.min_inlier_fraction * double(pts.size()))));
  if (plane.inliers < need)
    fail(what, ": no plane: the best plane has ", plane.inliers, " inliers of ", pts.size(),
         " finite points (need ", need, " within ", options.distance_threshold_m * 1000, " mm)");
  if (constrained ? plane.normal.dot(axis) < 0 : plane.d < 0) {
    plane.normal = -plane.normal;
    plane.d = -plane.d;
  }
  return plane;
}

Eigen::Isometry3d world_from_plane(const Plane& plane) {
  const std::string what = "world_from_plane";
  const double len = plane.normal.norm();
  if (!std::isfinite(len) || std::abs(len - 1) > 1e-6 || !std::isfinite(plane.d))
    fail(what, ": plane normal must be unit length, got |n| = ", len);
  Eigen::Vector3d z = plane.normal;
  double d = plane.d;
  if (d < 0) {
    z = -z;
    d = -d;
  }
  if (d < 1e-6) fail(what, ": the plane passes through the camera (distance ", d, " m)");
  // Origin: optical axis ∩ plane when it meets the plane steeply enough, else the camera's foot.
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  const double cos_axis = -z.dot(axis);  // > 0 when the camera looks towards the plane
  Eigen::Vector3d origin = -d * z;       // foot of the camera on the plane
  if (cos_axis > std::sin(10.0 * M_PI / 180.0)) origin = axis * (d / cos_axis);
  // x: the camera x axis projected onto the plane (camera y if x is nearly along the normal).
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - z * z.x();
  if (x.norm() < 1e-3) x = Eigen::Vector3d::UnitY() - z * z.y();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  // camera_from_world has the world axes as columns; invert for world_from_camera.
  Eigen::Isometry3d camera_from_world = Eigen::Isometry3d::Identity();
  camera_from_world.linear().col(0) = x;
  camera_from_world.linear().col(1) = y;
  camera_from_world.linear().col(2) = z;
  camera_from_world.translation() = origin;
  return camera_from_world.inverse();
}

}  // namespace xg::pcl_impl
