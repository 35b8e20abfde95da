#pragma once
// Scene rendering with OSMesa: objects on a table (z = 0, z up, metres), seen
//   - from straight above, orthographically: the canonical Scene (RGB, height, valid, labels);
//   - through a pinhole camera: an RgbdFrame (RGB, depth along the optical axis), optionally
//     with a sensor noise model.
// Colour is flat-shaded per triangle from one directional light; labels come from a second pass
// that writes each object's label as its colour.
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

#include "core/gripper/mesh.h"
#include "core/scene/scene.h"

namespace xg {

struct RenderItem {
  TriangleSoup mesh;   // world frame, metres
  cv::Vec3b colour;    // BGR
  uint16_t label = 0;  // > 0 for an object
};

struct TopDownOptions {
  int rows = kDefaultSceneSize, cols = kDefaultSceneSize;
  double m_per_px = kDefaultMetresPerPixel;
  Eigen::Vector2d centre_xy{0, 0};        // world point at the image centre
  cv::Vec3b table_colour{150, 160, 170};  // BGR
};

// The canonical top-down view. height = max z under each pixel (0 on the table), valid = 255
// everywhere, objects = label of the top surface.
Scene render_top_down(const std::vector<RenderItem>& items, const TopDownOptions& options = {});

struct DepthNoise {
  bool enabled = true;
  double sigma_base_m = 0.001;  // depth noise sigma = base + quad * (z - 0.4 m)^2
  double sigma_quad_per_m = 0.0019;
  double edge_jump_m = 0.01;  // depth discontinuities above this lose their pixels...
  int edge_width_px = 1;      // ...this far on each side
  double dropout = 0.01;      // fraction of other pixels lost at random
};

struct CameraRenderOptions {
  CameraIntrinsics intrinsics{320, 320, 159.5, 119.5, 320, 240};
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  DepthNoise noise;
  uint64_t seed = 0;  // noise seed
  double table_half_extent_m = 1.0;
  cv::Vec3b table_colour{150, 160, 170};
};

// A perspective RGB-D view (depth 0 = missing). Deterministic for a seed.
RgbdFrame render_camera(const std::vector<RenderItem>& items, const CameraRenderOptions& options);

// A camera at `eye` looking at `target` with world +z as the up hint (camera y down in image).
Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

}  // namespace xg
