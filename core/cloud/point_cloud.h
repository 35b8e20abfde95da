#pragma once
// PointCloud: xgrasp's point cloud in plain types (PCL stays inside core/cloud/*.cpp, so users of
// this header do not compile PCL). Points in metres, in whatever frame the producer states
// (camera frame from depth: x right, y down, z forward; world frame after a pose: z up).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstddef>
#include <vector>

#include "core/scene/camera.h"

namespace xg {

struct PointCloud {
  // Metres. Organised clouds keep missing measurements as NaN points so that index = v*width+u.
  std::vector<Eigen::Vector3f> points;
  // Colour per point, BGR like every cv::Mat in xgrasp; empty when the cloud has no colour.
  std::vector<cv::Vec3b> colors;
  // Organised clouds: width x height grid (height > 1). Unorganised: width = size(), height = 1.
  int width = 0;
  int height = 0;

  size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool has_color() const { return !colors.empty(); }
  bool organised() const { return height > 1; }
  // Number of points whose three coordinates are finite.
  size_t count_finite() const;
  // Throws xg::Error naming `what` when colours or the grid size disagree with the points.
  void validate(const std::string& what) const;
};

// Back-projects a depth image (CV_32F metres along the optical axis; 0, negative, NaN or inf =
// missing) through pinhole intrinsics into an organised cloud in the camera frame: pixel (u, v)
// with depth z gives deproject(intrinsics, u, v, z) (core/scene/from_camera.h: ((u - cx) z / fx,
// (v - cy) z / fy, z)); missing pixels become NaN points.
// `bgr` (CV_8UC3, same size) colours the points when given. Throws xg::Error when the depth is not
// CV_32F, sizes disagree with the intrinsics or the intrinsics are invalid.
PointCloud cloud_from_depth(const cv::Mat& depth, const CameraIntrinsics& intrinsics,
                            const cv::Mat& bgr = cv::Mat());
// The frame's depth and colour as an organised cloud in the camera frame.
PointCloud cloud_from_rgbd(const RgbdFrame& frame);

// Applies `pose` to every point (NaN points stay NaN); organisation and colours are kept.
PointCloud transform_cloud(const PointCloud& cloud, const Eigen::Isometry3d& pose);
// The finite points only, as an unorganised cloud (colours kept).
PointCloud remove_invalid(const PointCloud& cloud);

}  // namespace xg
