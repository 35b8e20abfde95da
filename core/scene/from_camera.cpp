#include "core/scene/from_camera.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "core/cloud/segment.h"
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

std::optional<Eigen::Vector3d> deproject_onto_plane(const CameraIntrinsics& k,
                                                    const Eigen::Isometry3d& world_from_camera,
                                                    double u, double v, double h) {
  const Eigen::Vector3d ray = deproject(k, u, v, 1.0);  // camera frame, depth 1
  const Eigen::Matrix3d r = world_from_camera.linear();
  const Eigen::Vector3d t = world_from_camera.translation();
  const double denom = r.row(2).dot(ray);
  if (!(std::abs(denom) > 1e-9)) return std::nullopt;
  const double s = (h - t.z()) / denom;
  if (!(s > 0)) return std::nullopt;
  return Eigen::Vector3d(r * (s * ray) + t);
}

void SceneFromCloudOptions::validate(const std::string& what) const {
  SceneGrid::validate(what);
  if (fill_min_neighbours < 1 || fill_min_neighbours > 8)
    fail(what, ": fill_min_neighbours must be in [1, 8], got ", fill_min_neighbours);
  if (refine_pose_with_plane) pose_refine.validate(what);
}

void PoseRefineOptions::validate(const std::string& what) const {
  auto in = [&](double x, double lo, double hi) { return std::isfinite(x) && x > lo && x <= hi; };
  if (!in(search_band_m, 0, 10))
    fail(what, ": pose_refine.search_band must be in (0, 10000] mm, got ", search_band_m * 1000,
         " mm");
  if (!in(max_normal_angle_rad, 0, M_PI / 2 - 1e-6))
    fail(what, ": pose_refine.max_normal_angle must be in (0, 90) degrees, got ",
         max_normal_angle_rad * 180 / M_PI);
  if (!in(min_inlier_fraction, -1e-12, 1))
    fail(what, ": pose_refine.min_inlier_fraction must be in [0, 1], got ", min_inlier_fraction);
  if (!in(below_margin_m, 0, 10) || !in(min_below_fraction, 0, 1e6))
    fail(what,
         ": pose_refine.below_margin must be in (0, 10000] mm and min_below_fraction > 0, got ",
         below_margin_m * 1000, " mm and ", min_below_fraction);
  if (!in(tolerance_m, -1e-12, 10))
    fail(what, ": pose_refine.tolerance must be in [0, 10000] mm, got ", tolerance_m * 1000, " mm");
  if (max_points < 100) fail(what, ": pose_refine.max_points must be >= 100, got ", max_points);
  if (!in(max_shift_m, 0, 100) || !in(max_tilt_rad, 0, M_PI / 2))
    fail(what, ": pose_refine.max_shift must be > 0 and max_tilt in (0, 90] degrees, got ",
         max_shift_m * 1000, " mm and ", max_tilt_rad * 180 / M_PI, " degrees");
}

namespace {

std::string mm_deg(double z_m, double tilt_rad) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%+.1f mm at the canvas centre, tilted %.1f deg", z_m * 1000,
                tilt_rad * 180 / M_PI);
  return buf;
}

// Height of plane n·p + d = 0 (n.z > 0) over world (x, y).
double plane_z(const Plane& p, double x, double y) {
  return -(p.normal.x() * x + p.normal.y() * y + p.d) / p.normal.z();
}

}  // namespace

FloorLevelling level_on_floor(const PointCloud& cloud, const SceneFromCloudOptions& o) {
  const std::string what = "level_on_floor";
  o.validate(what);
  const PoseRefineOptions& r = o.pose_refine;
  r.validate(what);  // also when refine_pose_with_plane is off (a direct call)
  FloorLevelling out;
  out.levelling.method = "pose";
  // The searched points: over the canvas, within the band about z = 0.
  const double hx = o.cols * o.m_per_px / 2, hy = o.rows * o.m_per_px / 2;
  const double cx = o.centre_xy.x(), cy = o.centre_xy.y();
  PointCloud near;
  near.points.reserve(cloud.size() / 2);
  for (const Eigen::Vector3f& p : cloud.points)
    if (finite3(p) && std::abs(p.x() - cx) <= hx && std::abs(p.y() - cy) <= hy &&
        std::abs(p.z()) <= r.search_band_m)
      near.points.push_back(p);
  if (near.size() > r.max_points) {  // a regular subsample: the fit and its counts on fewer points
    const size_t stride = (near.size() + r.max_points - 1) / r.max_points;
    size_t k = 0;
    for (size_t i = 0; i < near.size(); i += stride) near.points[k++] = near.points[i];
    near.points.resize(k);
  }
  near.width = uint32_t(near.points.size());
  near.height = 1;
  PlaneFitOptions fit = o.plane;
  fit.axis = Eigen::Vector3d::UnitZ();
  fit.max_axis_angle_rad = r.max_normal_angle_rad;
  fit.min_inlier_fraction = 0;  // checked below, with a message of our own
  const size_t need =
      std::max(fit.min_inliers, size_t(std::ceil(r.min_inlier_fraction * double(near.size()))));
  const std::string band = " within " + std::to_string(int(std::lround(r.search_band_m * 1000))) +
                           " mm of the pose's z = 0 over the canvas";
  if (near.size() < need || near.size() < 3) {
    out.levelling.warning = "no floor: " + std::to_string(near.size()) + " points" + band +
                            " (need " + std::to_string(need) + "); the pose is kept as given";
    return out;
  }
  Plane floor;
  try {
    floor = fit_support_plane(near, fit);
  } catch (const Error& e) {
    out.levelling.warning =
        std::string("no floor") + band + " (" + e.what() + "); the pose is kept as given";
    return out;
  }
  // The floor supports everything: a plane with many points well below it is an object's top.
  for (int round = 0; round < 3; ++round) {
    PointCloud below;
    for (const Eigen::Vector3f& p : near.points)
      if (floor.distance(p.cast<double>()) < -r.below_margin_m) below.points.push_back(p);
    below.width = uint32_t(below.points.size());
    below.height = 1;
    if (double(below.size()) <
        std::max(double(fit.min_inliers), r.min_below_fraction * double(floor.inliers)))
      break;
    try {
      const Plane lower = fit_support_plane(below, fit);
      if (std::acos(std::clamp(lower.normal.z(), -1.0, 1.0)) > r.max_tilt_rad ||
          double(lower.inliers) < r.min_below_fraction * double(floor.inliers))
        break;
      floor = lower;
    } catch (const Error&) {
      break;
    }
  }
  const double tilt = std::acos(std::clamp(floor.normal.z(), -1.0, 1.0));
  const double z0 = tilt < M_PI / 2 - 1e-6 ? plane_z(floor, cx, cy) : 0;
  if (floor.inliers < need) {
    out.levelling.warning = "no floor: the best level plane (" + mm_deg(z0, tilt) + ") holds " +
                            std::to_string(floor.inliers) + " of " + std::to_string(near.size()) +
                            " points" + band + " (need " + std::to_string(need) +
                            "); the pose is kept as given";
    return out;
  }
  if (tilt > r.max_tilt_rad || std::abs(z0) > r.max_shift_m) {
    char lim[64];
    std::snprintf(lim, sizeof lim, "%.0f mm or %.0f deg", r.max_shift_m * 1000,
                  r.max_tilt_rad * 180 / M_PI);
    out.levelling.warning = "the plane found (" + mm_deg(z0, tilt) + ") is further than " + lim +
                            " from the pose's z = 0, so it is not taken for the floor; the pose "
                            "is kept as given";
    return out;
  }
  out.floor = floor;
  out.levelling.floor_found = true;
  out.levelling.floor_offset_m = z0;
  out.levelling.floor_tilt_rad = tilt;
  double worst = 0;
  for (int sx = -1; sx <= 1; sx += 2)
    for (int sy = -1; sy <= 1; sy += 2)
      worst = std::max(worst, std::abs(plane_z(floor, cx + sx * hx, cy + sy * hy)));
  if (worst <= r.tolerance_m) return out;  // the pose agrees with the floor
  // Tilt about the floor point over the canvas centre, then put that point at z = 0.
  const Eigen::Vector3d p0(cx, cy, z0);
  const Eigen::Matrix3d rot =
      Eigen::Quaterniond::FromTwoVectors(floor.normal, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  out.correction.linear() = rot;
  out.correction.translation() = Eigen::Vector3d(cx, cy, 0) - rot * p0;
  out.levelling.method = "pose+plane";
  return out;
}

WorldCloud world_cloud_from_camera_cloud(const PointCloud& camera_cloud,
                                         const std::optional<Eigen::Isometry3d>& world_from_camera,
                                         const SceneFromCloudOptions& options) {
  camera_cloud.validate("world_cloud_from_camera_cloud");
  WorldCloud out;
  if (world_from_camera) {
    out.world_from_camera = *world_from_camera;
    out.cloud = transform_cloud(camera_cloud, out.world_from_camera);
    out.levelling.method = "pose";
    if (options.refine_pose_with_plane) {
      const FloorLevelling f = level_on_floor(out.cloud, options);
      out.levelling = f.levelling;
      if (f.levelling.method == "pose+plane") {
        out.world_from_camera = f.correction * out.world_from_camera;
        out.cloud = transform_cloud(camera_cloud, out.world_from_camera);
      }
    }
    return out;
  }
  out.plane = fit_support_plane(camera_cloud, options.plane);
  out.world_from_camera = world_from_plane(*out.plane);
  out.cloud = transform_cloud(camera_cloud, out.world_from_camera);
  out.levelling.method = "plane";
  out.levelling.floor_found = true;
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
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!finite3(p)) continue;
    const Eigen::Vector2d uv = o.world_to_pixel(p.x(), p.y());
    const double fu = std::floor(uv.x() + 0.5), fv = std::floor(uv.y() + 0.5);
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

namespace {

// scene_from_world_cloud with optional per-point labels (nullptr: no ground truth).
Scene scene_from_cloud_labels(const PointCloud& cloud, const SceneFromCloudOptions& o,
                              const uint16_t* labels, const std::string& family) {
  const cv::Mat index = scene_point_index(cloud, o);
  Scene s;
  s.m_per_px = o.m_per_px;
  s.source = "cloud";
  s.rgb = cv::Mat(o.rows, o.cols, CV_8UC3, cv::Scalar(0, 0, 0));
  s.height = cv::Mat(o.rows, o.cols, CV_32F, cv::Scalar(0));
  s.valid = cv::Mat(o.rows, o.cols, CV_8U, cv::Scalar(0));
  if (labels) s.objects = cv::Mat(o.rows, o.cols, CV_16U, cv::Scalar(0));
  std::set<uint16_t> shown;
  for (int v = 0; v < o.rows; ++v)
    for (int u = 0; u < o.cols; ++u) {
      const int w = index.at<int>(v, u);
      if (w < 0) continue;
      s.height.at<float>(v, u) = std::max(0.0f, cloud.points[size_t(w)].z());
      s.valid.at<uint8_t>(v, u) = 255;
      s.rgb.at<cv::Vec3b>(v, u) =
          cloud.has_color() ? cloud.colors[size_t(w)] : cv::Vec3b(128, 128, 128);
      if (labels && labels[w]) {
        s.objects.at<uint16_t>(v, u) = labels[w];
        shown.insert(labels[w]);
      }
    }
  for (uint16_t l : shown) s.object_info.push_back({int(l), family, false, 0});
  return s;
}

}  // namespace

Scene scene_from_world_cloud(const PointCloud& cloud, const SceneFromCloudOptions& o) {
  cloud.validate("scene_from_world_cloud");
  return scene_from_cloud_labels(cloud, o, nullptr, "");
}

Scene scene_from_world_cloud(const PointCloud& cloud, const SceneFromCloudOptions& o,
                             const std::vector<uint16_t>& point_labels, const std::string& family) {
  cloud.validate("scene_from_world_cloud");
  if (point_labels.size() != cloud.size())
    fail("scene_from_world_cloud: ", point_labels.size(), " point labels for ", cloud.size(),
         " points");
  return scene_from_cloud_labels(cloud, o, point_labels.data(), family);
}

FrameScene scene_from_camera(const PointCloud& camera_cloud, const SceneFromCloudOptions& options,
                             const CameraCloudInfo& info) {
  options.validate("scene_from_camera");
  FrameScene out;
  out.world = world_cloud_from_camera_cloud(camera_cloud, info.world_from_camera, options);
  out.scene = info.point_labels ? scene_from_world_cloud(out.world.cloud, options,
                                                         *info.point_labels, info.family)
                                : scene_from_world_cloud(out.world.cloud, options);
  out.scene.camera = info.camera;
  out.scene.world_from_camera = scene_from_world(options) * out.world.world_from_camera;
  out.scene.levelling = out.world.levelling;
  if (info.segment) out.segments = segment_objects(out.world.cloud, options);
  return out;
}

FrameScene scene_from_camera(const RgbdFrame& frame, const SceneFromCloudOptions& options,
                             const cv::Mat& labels, const std::string& family, bool segment) {
  const std::string what = "scene_from_camera";
  options.validate(what);
  frame.intrinsics.validate(what + ": intrinsics");
  CameraCloudInfo info;
  if (frame.has_pose) info.world_from_camera = frame.world_from_camera;
  info.camera = frame.intrinsics;
  info.family = family;
  info.segment = segment;
  std::vector<uint16_t> point_labels;
  if (!labels.empty()) {
    if (labels.size() != frame.depth.size())
      fail(what, ": labels are ", labels.cols, " x ", labels.rows, ", the depth image is ",
           frame.depth.cols, " x ", frame.depth.rows);
    if (labels.type() != CV_16U && labels.type() != CV_8U)
      fail(what, ": labels must be a 16-bit (or 8-bit) one-channel image, got type ",
           labels.type());
    cv::Mat l16;
    labels.convertTo(l16, CV_16U);
    // The organised cloud keeps one point per depth pixel (index v * width + u), so the labels
    // travel with their points through levelling and reprojection.
    point_labels.resize(size_t(l16.total()));
    for (int v = 0; v < l16.rows; ++v)
      std::copy_n(l16.ptr<uint16_t>(v), l16.cols, point_labels.begin() + ptrdiff_t(v) * l16.cols);
    info.point_labels = &point_labels;
  }
  FrameScene out = scene_from_camera(cloud_from_rgbd(frame), options, info);
  out.scene.source = "rgbd";
  return out;
}

Scene scene_from_rgbd(const RgbdFrame& frame, const SceneFromCloudOptions& options) {
  return scene_from_camera(frame, options).scene;
}

Scene scene_from_rgbd(const RgbdFrame& frame, const SceneFromCloudOptions& options,
                      const cv::Mat& labels, const std::string& family) {
  if (labels.empty())  // an empty label image is a wrong size, not "no labels"
    fail("scene_from_rgbd: labels are 0 x 0, the depth image is ", frame.depth.cols, " x ",
         frame.depth.rows);
  return scene_from_camera(frame, options, labels, family).scene;
}

}  // namespace xg
