#pragma once
// Analytic RGB-D fixtures for the cloud and formats tests: boxes standing on a table (world z = 0)
// seen by a pinhole camera, depth computed by exact ray casting, plus footprint/IoU helpers.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/common/error.h"
#include "core/scene/camera.h"
#include "core/scene/scene.h"

namespace xg::test {

struct SynthBox {
  Eigen::Vector2d centre;  // world xy, metres
  Eigen::Vector2d size;    // full extent along its own x and y, metres
  double height = 0;       // metres
  double yaw = 0;          // radians, about world +z
  cv::Vec3b bgr{40, 40, 200};
  // True when world (x, y) lies inside the box's footprint.
  bool contains_xy(double x, double y) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    const double dx = x - centre.x(), dy = y - centre.y();
    const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
    return std::abs(lx) <= size.x() / 2 && std::abs(ly) <= size.y() / 2;
  }
};

struct SynthScene {
  CameraIntrinsics k{600, 600, 319.5, 239.5, 640, 480};
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  std::vector<SynthBox> boxes;
  cv::Vec3b table_bgr{120, 140, 160};
  // The surface under the boxes hit by the ray o + t d (d has camera z 1): t (+inf: none) and
  // its colour. Unset: the table z = 0 everywhere, in table_bgr.
  std::function<double(const Eigen::Vector3d& o, const Eigen::Vector3d& d, cv::Vec3b& colour)>
      ground;
};

// A camera at `eye` looking at `target`; its x axis is world +x made perpendicular to the view.
inline Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - z * z.x();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = eye;
  return pose;
}

// Two boxes on a table, camera 0.55 m up, tilted and turned a little.
inline SynthScene two_boxes() {
  SynthScene s;
  s.world_from_camera = look_at({0.07, -0.16, 0.55}, {0, 0, 0});
  s.boxes.push_back({{0.03, -0.01}, {0.07, 0.045}, 0.03, 20 * M_PI / 180, {40, 40, 200}});
  s.boxes.push_back({{-0.07, 0.06}, {0.04, 0.04}, 0.05, 0, {200, 60, 40}});
  return s;
}

// Ray-box hit distance (slabs in the box frame), or +inf.
inline double hit_box(const SynthBox& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  const Eigen::Vector3d lo(c * (o.x() - b.centre.x()) + s * (o.y() - b.centre.y()),
                           -s * (o.x() - b.centre.x()) + c * (o.y() - b.centre.y()), o.z());
  const Eigen::Vector3d ld(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  const Eigen::Vector3d lo_b(-b.size.x() / 2, -b.size.y() / 2, 0);
  const Eigen::Vector3d hi_b(b.size.x() / 2, b.size.y() / 2, b.height);
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(ld[a]) < 1e-15) {
      if (lo[a] < lo_b[a] || lo[a] > hi_b[a]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double ta = (lo_b[a] - lo[a]) / ld[a], tb = (hi_b[a] - lo[a]) / ld[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return std::numeric_limits<double>::infinity();
  }
  return t0 > 0 ? t0 : std::numeric_limits<double>::infinity();
}

// Exact depth (camera z, metres) and colour of the scene; has_pose = false.
inline RgbdFrame render(const SynthScene& s) {
  RgbdFrame f;
  f.intrinsics = s.k;
  f.depth = cv::Mat(s.k.height, s.k.width, CV_32F, cv::Scalar(0));
  f.rgb = cv::Mat(s.k.height, s.k.width, CV_8UC3, cv::Scalar(0, 0, 0));
  const Eigen::Matrix3d r = s.world_from_camera.linear();
  const Eigen::Vector3d o = s.world_from_camera.translation();
  for (int v = 0; v < s.k.height; ++v)
    for (int u = 0; u < s.k.width; ++u) {
      const Eigen::Vector3d dc((u - s.k.cx) / s.k.fx, (v - s.k.cy) / s.k.fy, 1);
      const Eigen::Vector3d d = r * dc;  // t along d is camera z
      cv::Vec3b colour = s.table_bgr;
      double best = s.ground    ? s.ground(o, d, colour)
                    : d.z() < 0 ? -o.z() / d.z()
                                : std::numeric_limits<double>::infinity();
      for (const SynthBox& b : s.boxes) {
        const double t = hit_box(b, o, d);
        if (t < best) {
          best = t;
          colour = b.bgr;
        }
      }
      if (!std::isfinite(best)) continue;
      f.depth.at<float>(v, u) = float(best);
      f.rgb.at<cv::Vec3b>(v, u) = colour;
    }
  return f;
}

// The true table plane in the camera frame: n (towards the camera) and d with n·p + d = 0.
inline std::pair<Eigen::Vector3d, double> true_plane(const SynthScene& s) {
  const Eigen::Isometry3d cam_from_world = s.world_from_camera.inverse();
  Eigen::Vector3d n = cam_from_world.linear() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d p = cam_from_world * Eigen::Vector3d::Zero();
  double d = -n.dot(p);
  if (d < 0) {
    n = -n;
    d = -d;
  }
  return {n, d};
}

// CV_8U mask (255 inside) of the analytic footprint of box `index` (-1: every box) in `scene`'s
// pixels. The scene's world frame relates to the synthetic world through the camera:
// true_world = synth.world_from_camera * scene.world_from_camera^-1 * scene_world.
inline cv::Mat analytic_footprint(const SynthScene& synth, const Scene& scene, int index = -1) {
  const Eigen::Isometry3d true_from_scene =
      synth.world_from_camera * scene.world_from_camera.inverse();
  cv::Mat out(scene.rows(), scene.cols(), CV_8U, cv::Scalar(0));
  for (int v = 0; v < scene.rows(); ++v)
    for (int u = 0; u < scene.cols(); ++u) {
      const Eigen::Vector2d xy = scene.pixel_to_world(u, v);
      for (size_t b = 0; b < synth.boxes.size(); ++b) {
        if (index >= 0 && int(b) != index) continue;
        const Eigen::Vector3d p =
            true_from_scene * Eigen::Vector3d(xy.x(), xy.y(), synth.boxes[b].height);
        if (synth.boxes[b].contains_xy(p.x(), p.y())) out.at<uint8_t>(v, u) = 255;
      }
    }
  return out;
}

inline double iou(const cv::Mat& a, const cv::Mat& b) {
  int inter = 0, uni = 0;
  for (int v = 0; v < a.rows; ++v)
    for (int u = 0; u < a.cols; ++u) {
      const bool x = a.at<uint8_t>(v, u) != 0, y = b.at<uint8_t>(v, u) != 0;
      inter += x && y;
      uni += x || y;
    }
  return uni ? double(inter) / uni : 0.0;
}

// The xg::Error message `fn` throws ("" and a test failure when it does not throw).
inline std::string error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an xg::Error";
  return "";
}

}  // namespace xg::test
