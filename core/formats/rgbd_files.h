#pragma once
// A plain RGB-D capture from disk: colour image + depth image + camera JSON → RgbdFrame.
//
// Camera JSON (pixels; depth_scale in metres per depth unit; pose row-major, optional):
//   {"fx": 615.0, "fy": 615.0, "cx": 320.0, "cy": 240.0, "width": 640, "height": 480,
//    "depth_scale": 0.001, "world_from_camera": [16 numbers, row-major 4x4]}
// world_from_camera maps camera points (x right, y down, z forward) into the world (table) frame,
// z up with the table at z = 0; without it the support plane is fitted (core/cloud/plane.h).
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstddef>
#include <optional>
#include <string>

#include "core/scene/camera.h"

namespace xg {

struct CameraFile {
  CameraIntrinsics intrinsics;
  double depth_scale = 0.001;  // metres per unit of an integer depth image (0.001: millimetres)
  std::optional<Eigen::Isometry3d> world_from_camera;
};

// Reads a camera JSON. Throws xg::Error naming the file and the key: missing file, bad JSON,
// missing or non-numeric field, zero/negative/NaN focal length, empty size, depth_scale <= 0,
// pose that is not 16 numbers or not a rigid transform (orthonormal rotation, last row 0 0 0 1).
CameraFile load_camera_json(const std::string& path);

struct DepthImage {
  cv::Mat metres;      // CV_32F metres, 0 where missing
  size_t invalid = 0;  // pixels that were NaN, inf or negative (now 0 = missing)
  size_t missing = 0;  // pixels that are 0 (missing) in the result, invalid ones included
};

// Reads a depth image: 16-bit integer (PNG) scaled by depth_scale (0 = missing), or float (TIFF,
// 32 or 64 bit) taken as metres. NaN, inf and negative values are counted and become missing.
// Throws xg::Error naming the file when it is missing or corrupt, has several channels, is 8-bit,
// or has no valid depth at all.
DepthImage load_depth_image(const std::string& path, double depth_scale = 0.001);

// Colour (any 8-bit image, made BGR) + depth + camera JSON → RgbdFrame (has_pose when the JSON has
// world_from_camera). `rgb_path` may be empty: the frame then gets a grey image. Throws xg::Error
// naming the file when images and intrinsics disagree in size or any loader above fails.
RgbdFrame load_rgbd(const std::string& rgb_path, const std::string& depth_path,
                    const std::string& camera_json_path);

}  // namespace xg
