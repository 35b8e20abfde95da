#pragma once
// Camera data → canonical Scene: depth → cloud (camera frame) → world frame (the frame's pose, or
// the fitted support plane) → orthographic top-down reprojection (DESIGN.md "Canonical scene").
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <optional>

#include "core/cloud/plane.h"
#include "core/cloud/point_cloud.h"
#include "core/scene/scene.h"

namespace xg {

struct SceneFromCloudOptions {
  int rows = kDefaultSceneSize;  // scene size, pixels
  int cols = kDefaultSceneSize;
  double m_per_px = kDefaultMetresPerPixel;             // scene resolution, metres per pixel
  Eigen::Vector2d centre_xy = Eigen::Vector2d::Zero();  // world xy (metres) at the scene centre
  PlaneFitOptions plane;                                // support-plane fit, used without a pose
  bool fill_holes = true;  // fill missing pixels from measured 8-neighbours (one pass)
  // ... when at least this many of the 8 are measured. 4 fills isolated dropouts and cracks but
  // leaves the straight edge of a larger unknown region (an occlusion shadow: 3 measured
  // neighbours) unknown, so objects do not grow into their shadows.
  int fill_min_neighbours = 4;
  // Throws xg::Error naming `what` and the bad value (size, resolution, fill count).
  void validate(const std::string& what) const;
};

// A cloud in the world (table) frame and how it got there.
struct WorldCloud {
  PointCloud cloud;  // world frame: z up, support plane at z = 0
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  std::optional<Plane> plane;  // the fitted plane (camera frame) when no pose given
};

// Moves a camera-frame cloud into the world frame: with `world_from_camera` as given, or else
// through the fitted support plane (world_from_plane). Throws when no plane can be fitted.
WorldCloud world_cloud_from_camera_cloud(const PointCloud& camera_cloud,
                                         const std::optional<Eigen::Isometry3d>& world_from_camera,
                                         const SceneFromCloudOptions& options);
// The frame's depth as a world cloud (its pose when has_pose, else the fitted plane).
WorldCloud world_cloud_from_rgbd(const RgbdFrame& frame, const SceneFromCloudOptions& options);

// Which point each scene pixel shows: CV_32S rows x cols, the index into world_cloud.points of the
// highest point (largest z) that falls in the pixel (z-buffer), -1 where no point falls. Pixel
// (u, v) covers world x = centre.x + (u - (cols-1)/2) m_per_px ± half a pixel, y = centre.y +
// ((rows-1)/2 - v) m_per_px ± half a pixel. With fill_holes, each empty pixel with at least
// fill_min_neighbours non-empty 8-neighbours (counted before filling: holes shrink by at most one
// pixel) takes the neighbour whose point is highest.
cv::Mat scene_point_index(const PointCloud& world_cloud, const SceneFromCloudOptions& options);

// Orthographic reprojection of a world-frame cloud into a Scene (source "cloud"): rgb from the
// winning point's colour (grey 128 when the cloud has none, black where nothing), height = its z
// clamped to >= 0 (metres above the plane), valid = 255 where a point (or a filled neighbour) is
// shown, else 0 with height 0. The scene's own world frame has its origin at centre_xy
// (Scene::pixel_to_world); world_from_camera is left as identity and camera unset.
Scene scene_from_world_cloud(const PointCloud& world_cloud, const SceneFromCloudOptions& options);

// depth → cloud → (pose or plane) → world → scene, source "rgbd". The scene records the camera
// intrinsics and world_from_camera in its own frame (origin moved to centre_xy). Throws xg::Error
// for bad options, bad frames (see cloud_from_depth) or when no support plane is found.
Scene scene_from_rgbd(const RgbdFrame& frame, const SceneFromCloudOptions& options);

}  // namespace xg
