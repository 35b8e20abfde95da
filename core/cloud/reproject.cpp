#include "core/cloud/reproject.h"

#include <cmath>

#include "core/common/error.h"

namespace xg {

namespace {

bool finite3(const Eigen::Vector3f& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

// World frame of the scene: the input world frame moved so that centre_xy is the origin.
Eigen::Isometry3d scene_from_world(const SceneFromCloudOptions& o) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(-o.centre_xy.x(), -o.centre_xy.y(), 0);
  return t;
}

}  // namespace

void SceneFromCloudOptions::validate(const std::string& what) const {
  if (rows < 1 || cols < 1 || rows > 16384 || cols > 16384)
    fail(what, ": scene size must be in [1, 16384], got ", cols, " x ", rows);
  if (!(m_per_px > 0.0001 && m_per_px < 0.05))
    fail(what, ": resolution ", m_per_px * 1000, " mm/px is outside (0.1, 50)");
  if (!centre_xy.allFinite()) fail(what, ": centre_xy must be finite");
  if (fill_min_neighbours < 1 || fill_min_neighbours > 8)
    fail(what, ": fill_min_neighbours must be in [1, 8], got ", fill_min_neighbours);
}

WorldCloud world_cloud_from_camera_cloud(const PointCloud& camera_cloud,
                                         const std::optional<Eigen::Isometry3d>& world_from_camera,
                                         const SceneFromCloudOptions& options) {
  camera_cloud.validate("world_cloud_from_camera_cloud");
  WorldCloud out;
  if (world_from_camera) {
    out.world_from_camera = *world_from_camera;
  } else {
    out.plane = fit_support_plane(camera_cloud, options.plane);
    out.world_from_camera = world_from_plane(*out.plane);
  }
  out.cloud = transform_cloud(camera_cloud, out.world_from_camera);
  return out;
}

WorldCloud world_cloud_from_rgbd(const RgbdFrame& frame, const SceneFromCloudOptions& options) {
  std::optional<Eigen::Isometry3d> pose;
  if (frame.has_pose) pose = frame.world_from_camera;
  return world_cloud_from_camera_cloud(cloud_from_rgbd(frame), pose, options);
}

cv::Mat scene_point_index(const PointCloud& cloud, const SceneFromCloudOptions& o) {
  o.validate("scene_point_index");
  cv::Mat index(o.rows, o.cols, CV_32S, cv::Scalar(-1));
  const double cu = (o.cols - 1) / 2.0, cv_ = (o.rows - 1) / 2.0;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!finite3(p)) continue;
    const double u = (p.x() - o.centre_xy.x()) / o.m_per_px + cu;
    const double v = cv_ - (p.y() - o.centre_xy.y()) / o.m_per_px;
    const double fu = std::floor(u + 0.5), fv = std::floor(v + 0.5);
    if (fu < 0 || fv < 0 || fu >= o.cols || fv >= o.rows) continue;
    int& w = index.at<int>(int(fv), int(fu));
    if (w < 0 || cloud.points[size_t(w)].z() < p.z()) w = int(i);
  }
  if (!o.fill_holes) return index;
  const cv::Mat before = index.clone();
  for (int v = 0; v < o.rows; ++v)
    for (int u = 0; u < o.cols; ++u) {
      if (before.at<int>(v, u) >= 0) continue;
      int count = 0, best = -1;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int nu = u + du, nv = v + dv;
          if ((du == 0 && dv == 0) || nu < 0 || nv < 0 || nu >= o.cols || nv >= o.rows) continue;
          const int w = before.at<int>(nv, nu);
          if (w < 0) continue;
          ++count;
          if (best < 0 || cloud.points[size_t(w)].z() > cloud.points[size_t(best)].z()) best = w;
        }
      if (count >= o.fill_min_neighbours) index.at<int>(v, u) = best;
    }
  return index;
}

Scene scene_from_world_cloud(const PointCloud& cloud, const SceneFromCloudOptions& o) {
  cloud.validate("scene_from_world_cloud");
  const cv::Mat index = scene_point_index(cloud, o);
  Scene s;
  s.m_per_px = o.m_per_px;
  s.source = "cloud";
  s.rgb = cv::Mat(o.rows, o.cols, CV_8UC3, cv::Scalar(0, 0, 0));
  s.height = cv::Mat(o.rows, o.cols, CV_32F, cv::Scalar(0));
  s.valid = cv::Mat(o.rows, o.cols, CV_8U, cv::Scalar(0));
  for (int v = 0; v < o.rows; ++v)
    for (int u = 0; u < o.cols; ++u) {
      const int w = index.at<int>(v, u);
      if (w < 0) continue;
      s.height.at<float>(v, u) = std::max(0.0f, cloud.points[size_t(w)].z());
      s.valid.at<uint8_t>(v, u) = 255;
      s.rgb.at<cv::Vec3b>(v, u) =
          cloud.has_color() ? cloud.colors[size_t(w)] : cv::Vec3b(128, 128, 128);
    }
  return s;
}

Scene scene_from_rgbd(const RgbdFrame& frame, const SceneFromCloudOptions& options) {
  options.validate("scene_from_rgbd");
  const WorldCloud world = world_cloud_from_rgbd(frame, options);
  Scene s = scene_from_world_cloud(world.cloud, options);
  s.source = "rgbd";
  s.camera = frame.intrinsics;
  s.world_from_camera = scene_from_world(options) * world.world_from_camera;
  return s;
}

}  // namespace xg
