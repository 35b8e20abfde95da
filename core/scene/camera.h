#pragma once
// Pinhole cameras. Intrinsics in pixels (OpenCV convention: u right, v down, pixel centres at
// integer coordinates); the camera frame is x right, y down, z forward (optical axis). Poses map
// camera coordinates into the world (table) frame: p_world = world_from_camera * p_camera.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <string>

namespace xg {

struct CameraIntrinsics {
  double fx = 0, fy = 0;  // focal lengths, pixels
  double cx = 0, cy = 0;  // principal point, pixels
  int width = 0, height = 0;
  // Throws xg::Error naming `what` and the bad value (zero/negative/NaN focal, empty size).
  void validate(const std::string& what) const;
};

// A perspective RGB-D view: what a robot's camera gives.
struct RgbdFrame {
  cv::Mat rgb;    // CV_8UC3 BGR, height x width
  cv::Mat depth;  // CV_32F metres along the optical axis (z); 0 = missing
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  bool has_pose = false;  // false when the pose is unknown (then the support plane is fitted)
};

}  // namespace xg
