#pragma once
// Camera data → canonical Scene: depth → cloud (camera frame) → world frame (the frame's pose, or
// the fitted support plane) → orthographic top-down reprojection (DESIGN.md "Canonical scene").
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/cloud/plane.h"
#include "core/cloud/point_cloud.h"
#include "core/scene/scene.h"

namespace xg {

// ---- Levelling a posed frame on its floor -------------------------------------------------------
// A given world_from_camera (hand-eye calibration, an "origin at the bin floor" convention) is
// often a few cm or degrees off, and heights are measured above the support plane (DESIGN.md
// "Real cameras": geometry is the anchor). So the floor is fitted in the pose's world frame and,
// when it disagrees with z = 0, the points are re-levelled onto it; the pose's x/y stay (the
// canvas is centred where the pose put it). The defaults of PoseRefineOptions:
inline constexpr double kPoseRefineSearchBandM = 0.10;  // floor sought within ±10 cm of z = 0
inline constexpr double kPoseRefineMaxNormalDeg = 15;   // RANSAC: normals within 15° of the pose z
inline constexpr double kPoseRefineToleranceM = 0.002;  // ≤ 2 mm off z = 0 anywhere: pose kept
inline constexpr double kPoseRefineMaxShiftM = 0.10;    // a correction beyond 10 cm or 15° means
inline constexpr double kPoseRefineMaxTiltDeg = 15;     // the plane found is not the floor
inline constexpr double kPoseRefineMinInlierFraction = 0.15;  // of the points over the canvas

struct PoseRefineOptions {
  // The floor is sought among the finite points over the canvas (the scene's xy footprint) whose
  // z in the pose's frame is within ±search_band_m of 0, ...
  double search_band_m = kPoseRefineSearchBandM;
  // ... as the dominant plane whose normal is within this of the pose's z (RANSAC, then least
  // squares on its inliers; PlaneFitOptions::axis), with SceneFromCloudOptions::plane's
  // distance threshold, iterations and minimum inlier count.
  double max_normal_angle_rad = kPoseRefineMaxNormalDeg * M_PI / 180;
  // The fit runs on a regular subsample of at most this many searched points (the floor is
  // large; ~5 ms per frame at 20000 on this machine).
  size_t max_points = 20000;
  // The floor is trusted when its inliers are at least this fraction of the searched points.
  double min_inlier_fraction = kPoseRefineMinInlierFraction;
  // A flat object top can outnumber the floor: when at least min_below_fraction as many points
  // as the plane has inliers lie more than below_margin_m under it, the plane among them is taken
  // instead (the floor supports everything; repeated while it applies).
  double below_margin_m = 0.01;
  double min_below_fraction = 0.2;
  // The pose is kept as it is when the fitted floor is within tolerance_m of z = 0 over the whole
  // canvas (its corners); beyond, the points are re-levelled onto it ("pose+plane").
  double tolerance_m = kPoseRefineToleranceM;
  // A floor more than max_shift_m from z = 0 at the canvas centre, or tilted more than
  // max_tilt_rad from the pose's z after refinement, is not the floor: the pose is kept, with a
  // warning (SceneLevelling::warning).
  double max_shift_m = kPoseRefineMaxShiftM;
  double max_tilt_rad = kPoseRefineMaxTiltDeg * M_PI / 180;
  // Throws xg::Error naming `what` and the bad value.
  void validate(const std::string& what) const;
};

struct SceneFromCloudOptions {
  int rows = kDefaultSceneSize;  // scene size, pixels
  int cols = kDefaultSceneSize;
  double m_per_px = kDefaultMetresPerPixel;             // scene resolution, metres per pixel
  Eigen::Vector2d centre_xy = Eigen::Vector2d::Zero();  // world xy (metres) at the scene centre
  PlaneFitOptions plane;  // support-plane fit: without a pose, and the floor fit of a posed frame
  // With a given pose: fit the floor in its world frame and re-level onto it when it disagrees
  // (PoseRefineOptions; SceneLevelling records what was done). false: the pose as given.
  bool refine_pose_with_plane = true;
  PoseRefineOptions pose_refine;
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
  // camera → world, the floor correction included ("pose+plane": correction * given pose).
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  std::optional<Plane> plane;  // the fitted plane (camera frame) when no pose given
  SceneLevelling levelling;    // "pose", "pose+plane" or "plane", with the floor found
};

// The floor of a cloud in a given pose's world frame (PoseRefineOptions) and the correction onto
// it: `correction` (world ← pose's world) is identity unless levelling.method is "pose+plane";
// then it tilts about the floor point over the canvas centre (centre_xy), by the rotation that
// takes the floor's normal onto +z, and moves that point to (centre_xy, 0). Never throws for a
// missing floor: levelling.warning says why the pose was kept. Throws xg::Error for bad options.
struct FloorLevelling {
  SceneLevelling levelling;  // method "pose" or "pose+plane"
  Eigen::Isometry3d correction = Eigen::Isometry3d::Identity();
  std::optional<Plane> floor;  // the trusted floor in the pose's world frame (normal up)
};
FloorLevelling level_on_floor(const PointCloud& posed_world_cloud,
                              const SceneFromCloudOptions& options);

// Moves a camera-frame cloud into the world frame: with `world_from_camera` as given (then, with
// refine_pose_with_plane, re-levelled onto the floor fitted in its frame: level_on_floor), or else
// through the fitted support plane (world_from_plane). Throws when no plane can be fitted without
// a pose (with a pose, a missing floor only keeps the pose).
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

// The same, carrying a label per point (ground truth: `point_labels` has one entry per cloud point,
// 0 = no object): the scene's `objects` show at each pixel the label of the point that pixel shows
// (the same z-buffer and hole filling as the height, so a mask lands exactly where its depth does),
// and object_info lists every label that shows in at least one pixel, ascending, with `family`.
// Throws xg::Error when the label count differs from the point count.
Scene scene_from_world_cloud(const PointCloud& world_cloud, const SceneFromCloudOptions& options,
                             const std::vector<uint16_t>& point_labels,
                             const std::string& family = "ground truth");

// depth → cloud → (pose, pose + floor, or plane) → world → scene, source "rgbd". The scene records
// the camera intrinsics, world_from_camera in its own frame (origin moved to centre_xy; the floor
// correction included) and how it was levelled (Scene::levelling). Throws xg::Error
// for bad options, bad frames (see cloud_from_depth) or when no support plane is found.
Scene scene_from_rgbd(const RgbdFrame& frame, const SceneFromCloudOptions& options);
// The same with the frame's own ground truth: `labels` (CV_16U, or CV_8U taken as labels, the
// depth image's size; 0 = no object, e.g. from labels_from_mask or labels_from_background) travel
// with the depth pixels through the same levelling and reprojection (scene_from_world_cloud with
// point labels), so the scene's `objects` are the frame's masks as the scene sees them. Pixels
// without depth carry no label (they show nothing). Throws xg::Error naming the sizes when the
// labels do not match the depth image, or for a label image of another type.
Scene scene_from_rgbd(const RgbdFrame& frame, const SceneFromCloudOptions& options,
                      const cv::Mat& labels, const std::string& family = "ground truth");

// ---- Ground truth of a real frame, in the depth image's pixels ----------------------------------
// A real-frame folder (DESIGN.md "Real cameras") marks its objects with a mask image or with an
// empty capture of the same view (the background). Both give a CV_16U instance label image of the
// depth image's size (0 = no object; labels 1..K, the largest instance first) for scene_from_rgbd.

struct FrameLabelOptions {
  // Background: a pixel is object where its depth is more than this much nearer than the
  // background's (both measured; a reading farther than the background is sensor noise at edges,
  // not an object, since objects can only occlude the empty view).
  double min_depth_difference_m = 0.02;
  // ... or where some colour channel differs from the background's by more than this fraction of
  // 255 (both colours given): thin, flat objects that a depth difference cannot tell.
  double min_colour_difference = 0.3;
  // Background depth missing (shadows, dark or shiny spots) is filled from the nearest measured
  // background pixels within this many pixels, so that an object standing in front of a hole is
  // still found by depth; farther from any measurement only the colour decides.
  int fill_background_px = 8;
  // Specks: 8-connected object regions of fewer pixels are dropped, and holes of fewer pixels
  // inside an object are filled (background difference and binary masks alike).
  int min_object_px = 100;
  // Throws xg::Error naming `what` and the bad value.
  void validate(const std::string& what) const;
};

// Labels from an empty capture: `depth` and `background_depth` CV_32F metres (0, NaN = missing),
// `bgr` and `background_bgr` CV_8UC3 (either may be empty: depth alone then decides). Object
// pixels (depth or colour difference, above), specks cleaned, split into instances by 8-connected
// components. A pixel without frame depth is object only by colour. Throws xg::Error naming the
// sizes when the images disagree, or for wrong types.
cv::Mat labels_from_background(const cv::Mat& depth, const cv::Mat& bgr,
                               const cv::Mat& background_depth, const cv::Mat& background_bgr,
                               const FrameLabelOptions& options = {});

// Labels from a mask image: CV_16U with two or more distinct non-zero values is a label image
// (kept as it is); otherwise (8-bit grey or colour, or 16-bit with one value) its non-zero pixels
// are object, specks cleaned, split into instances by 8-connected components. Throws xg::Error
// for an empty image or one of another depth.
cv::Mat labels_from_mask(const cv::Mat& mask, const FrameLabelOptions& options = {});

}  // namespace xg
