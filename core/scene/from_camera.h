#pragma once
// Camera frame → canonical Scene: the one module every camera input goes through (the Lua
// bindings and so the CLI, the C++ API and so Python, the dataset formats). Three parts:
//   - the pixel mappings: a camera pixel at its depth ↔ a point of the camera or world frame
//     (pinhole intrinsics and pose, below), and a scene pixel ↔ world xy (SceneGrid,
//     core/scene/grid.h);
//   - the options of the whole pipeline, SceneFromCloudOptions: the scene grid (size, resolution,
//     centre), hole filling, the support-plane fit and the levelling of a posed frame;
//   - the pipeline (docs/design.md "Canonical scene"): depth (+ colour, + pose) or a camera-frame
//     cloud → world cloud (the pose, the pose re-levelled on its floor, or the fitted support
//     plane) → orthographic top-down z-buffer → Scene (+ its PCL segments): scene_from_camera.
//     scene_from_rgbd, world_cloud_from_* and scene_from_world_cloud are its steps and shorthands.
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
#include "core/scene/camera.h"
#include "core/scene/grid.h"
#include "core/scene/scene.h"

namespace xg {

// ---- Camera pixel ↔ camera / world point ------------------------------------------------------
// Pinhole (core/scene/camera.h): pixel (u, v) (continuous, pixel centres at integers) at depth z
// (metres along the optical axis) shows the camera-frame point ((u - cx) z / fx, (v - cy) z / fy,
// z); world_from_camera takes it into the world. No checks (they run per pixel): validate the
// intrinsics once (CameraIntrinsics::validate).
inline Eigen::Vector3d deproject(const CameraIntrinsics& k, double u, double v, double z) {
  return {(u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z};
}
inline Eigen::Vector3d deproject(const CameraIntrinsics& k,
                                 const Eigen::Isometry3d& world_from_camera, double u, double v,
                                 double z) {
  return world_from_camera * deproject(k, u, v, z);
}
// And back: (u, v, z) of a camera-frame point (z its depth; u and v mean nothing when z <= 0),
// and of a world point seen through world_from_camera.
inline Eigen::Vector3d project(const CameraIntrinsics& k, const Eigen::Vector3d& p_camera) {
  return {k.fx * p_camera.x() / p_camera.z() + k.cx, k.fy * p_camera.y() / p_camera.z() + k.cy,
          p_camera.z()};
}
inline Eigen::Vector3d project(const CameraIntrinsics& k,
                               const Eigen::Isometry3d& world_from_camera,
                               const Eigen::Vector3d& p_world) {
  return project(k, world_from_camera.inverse() * p_world);
}
// The world point where the ray through pixel (u, v) meets the horizontal plane z = h of the
// world; nullopt when the ray runs parallel to it or the plane lies behind the camera.
std::optional<Eigen::Vector3d> deproject_onto_plane(const CameraIntrinsics& k,
                                                    const Eigen::Isometry3d& world_from_camera,
                                                    double u, double v, double h);

// ---- Levelling a posed frame on its floor -------------------------------------------------------
// A given world_from_camera (hand-eye calibration, an "origin at the bin floor" convention) is
// often a few cm or degrees off, and heights are measured above the support plane (docs/design.md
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

// ---- The workspace: how much of the world the scene covers
// --------------------------------------- The scene keeps its resolution (m_per_px); its size and
// centre are what the workspace needs.
enum class WorkspaceMode {
  kGrid,  // the grid as given: rows x cols at centre_xy (the default 224 px square)
  kSize,  // WorkspaceOptions::size_m at the grid's resolution, centred on centre_xy
  kAuto,  // fitted to the measured support region after levelling (below)
};
inline constexpr int kMinWorkspacePx = 32;                // the scene network's smallest input
inline constexpr int kMaxWorkspacePx = 4096;              // 6.1 m at 1.5 mm/px
inline constexpr double kWorkspaceSupportBandM = 0.01;    // support points: within 10 mm of z = 0
inline constexpr double kWorkspaceMinLineFraction = 0.1;  // of the median line

struct WorkspaceOptions {
  WorkspaceMode mode = WorkspaceMode::kGrid;
  // kSize: the extent along world x and y, metres: cols = round(size_m.x / m_per_px), rows =
  // round(size_m.y / m_per_px).
  Eigen::Vector2d size_m = Eigen::Vector2d::Zero();
  // kAuto: the support points are the levelled world points within support_band_m of z = 0 (for
  // a bin: its floor inside the walls; the table around it lies lower), marked on the pixels of
  // the scene grid they fall in, over the whole world. The extent along x (and y) runs from the
  // first to the last grid column (row) that holds at least min_line_fraction of the median
  // count of marked pixels of the columns (rows) that hold any: a robust extent (stray points
  // make sparse lines that do not count; a wall's foot along the edge adds nothing outside, and
  // a column left empty inside by the camera's pixel spacing does not cut the region); within
  // it, the same over the largest connected region of marked pixels (closed by one pixel: a
  // wall's outer foot or the table past a wall lies apart from the floor inside); widened by
  // margin_m on each side; the scene is centred on it. The levelling of a posed frame before
  // (level_on_floor) uses the grid as given as its canvas.
  double support_band_m = kWorkspaceSupportBandM;
  double min_line_fraction = kWorkspaceMinLineFraction;
  double margin_m = 0;
  int min_support_px = 100;  // fewer marked pixels: no support region (an error)
  // Either mode: a side of more than max_px (or fewer than kMinWorkspacePx) pixels is refused.
  int max_px = kMaxWorkspacePx;
  // Throws xg::Error naming `what` and the bad value.
  void validate(const std::string& what) const;
};

// ---- The options of the pipeline ----------------------------------------------------------------

// The scene grid is their base: rows x cols pixels at m_per_px, with
// world xy centre_xy at its centre (SceneGrid; the defaults 224 px at 1.5 mm/px).
struct SceneFromCloudOptions : SceneGrid {
  SceneFromCloudOptions() = default;
  explicit SceneFromCloudOptions(const SceneGrid& grid) : SceneGrid(grid) {}
  const SceneGrid& grid() const { return *this; }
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
  // Organised clouds (a camera's depth image): a pixel no point falls in, under a triangle of
  // three neighbouring camera pixels, shows that triangle's corner nearest to it, so a distant or
  // tilted camera, whose pixels land more than a scene pixel apart, still gives a closed surface.
  // Only small, smooth triangles count: at most surface_fill_max_px scene pixels across and
  // rising no more than across (45 degrees) or surface_fill_step_m; the step at an object's edge
  // and the shadow behind it stay unmeasured. Before the hole filling above.
  bool fill_surfaces = true;
  int surface_fill_max_px = 6;
  double surface_fill_step_m = 0.01;
  // The scene's size and centre: the grid above (kGrid, the default), a size in metres or fitted
  // to the support region (WorkspaceOptions; scene_from_camera applies it, Scene::workspace
  // records it).
  WorkspaceOptions workspace;
  // Throws xg::Error naming `what` and the bad value (size, resolution, centre, fill count, the
  // levelling and workspace options).
  void validate(const std::string& what) const;
};

// ---- The pipeline's steps -----------------------------------------------------------------------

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
// pixel) takes the neighbour whose point is highest. With fill_surfaces, an organised cloud's
// small smooth triangles first fill the pixels no point fell in (SceneFromCloudOptions).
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

// The grid a workspace asks for and its record (Scene::workspace, views 1): kGrid the options'
// grid; kSize its size at the options' resolution and centre; kAuto fitted to the support points
// of the world clouds (all of them: the union of several views' support regions), as
// WorkspaceOptions says. Throws xg::Error naming `what`: bad options, no support region, or a
// side outside [kMinWorkspacePx, max_px] (naming the size in mm and px).
struct WorkspaceGrid {
  SceneGrid grid;
  SceneWorkspace record;
};
WorkspaceGrid workspace_grid(const std::vector<const PointCloud*>& world_clouds,
                             const SceneFromCloudOptions& options, const std::string& what);

// ---- The pipeline -------------------------------------------------------------------------------

// What the pipeline gives: the scene, the world cloud it was drawn from and, when asked, the
// objects segmented in that cloud.
struct FrameScene {
  // Source "cloud" (callers name theirs: "rgbd", "cornell"), the camera intrinsics when given,
  // world_from_camera in the scene's own frame (the world frame moved so that centre_xy is the
  // origin; the floor correction included), how it was levelled, and the objects when point
  // labels were given.
  Scene scene;
  WorldCloud world;  // the cloud in the input's world frame, its pose, plane and levelling
  cv::Mat segments;  // CV_16U segment_objects(world.cloud) on the scene grid; empty unless asked
};

// What a cloud carries besides its points (all optional).
struct CameraCloudInfo {
  // camera → world when known (then levelled on its floor with refine_pose_with_plane); without
  // it the world frame is the fitted support plane.
  std::optional<Eigen::Isometry3d> world_from_camera;
  std::optional<CameraIntrinsics> camera;  // recorded as Scene::camera
  // Ground truth, one label per cloud point (0 = no object; scene_from_world_cloud with labels).
  const std::vector<uint16_t>* point_labels = nullptr;
  std::string family = "ground truth";  // SceneObject::family of the labelled objects
  bool segment = false;  // also segment the objects (FrameScene::segments; core/cloud/segment.h)
};

// The one pipeline: a camera-frame cloud (organised or not) → world cloud
// (world_cloud_from_camera_cloud) → scene (scene_from_world_cloud), recording the camera,
// world_from_camera and the levelling as FrameScene::scene says. Throws xg::Error for bad
// options, a bad cloud, labels of the wrong count, or when no support plane is found without a
// pose.
FrameScene scene_from_camera(const PointCloud& camera_cloud, const SceneFromCloudOptions& options,
                             const CameraCloudInfo& info = {});
// The same for an RGB-D frame (source "rgbd"): its depth (and colour) deprojected through its
// intrinsics (cloud_from_rgbd), its pose when has_pose, its intrinsics recorded. `labels`
// (CV_16U, or CV_8U taken as labels, the depth image's size; empty: none) are the frame's ground
// truth, travelling with the depth pixels (pixels without depth carry no label). Throws
// xg::Error naming the function and the bad value for bad intrinsics, sizes or label images.
FrameScene scene_from_camera(const RgbdFrame& frame, const SceneFromCloudOptions& options,
                             const cv::Mat& labels = cv::Mat(),
                             const std::string& family = "ground truth", bool segment = false);

// Several views of one workspace, one scene (source "rgbd"): each frame is levelled with its own
// pose and its own floor (world_cloud_from_rgbd), the workspace fitted to the union of their
// support regions (kAuto) and each view's world cloud drawn into the grid as scene_point_index
// draws it (its z-buffer and surfaces), the highest per pixel, then one hole filling: each
// pixel shows the highest surface any view measured there, coloured by the view whose point that
// is, and is valid where any view measured. labels (empty, or one image per frame; an empty image:
// none for that view) are the views' ground truth as in scene_from_camera; view k's labels are
// offset by the largest label of the views before it, so each view's objects keep their own
// labels (one object seen by two views shows as two). The scene's camera, world_from_camera and
// levelling are the first view's; workspace.views counts the views and workspace.view_levelling
// says how each was levelled. FrameScene::world is the fused cloud (unorganised). One frame is
// scene_from_camera(frame, ...) exactly. Throws xg::Error naming the function and the bad value:
// no frames, several frames and one without a pose ("views without world_from_camera cannot be
// fused"), a label count or image that does not match.
FrameScene scene_from_views(const std::vector<RgbdFrame>& frames,
                            const SceneFromCloudOptions& options,
                            const std::vector<cv::Mat>& labels = {},
                            const std::string& family = "ground truth", bool segment = false);

// depth → cloud → (pose, pose + floor, or plane) → world → scene, source "rgbd":
// scene_from_camera(frame, options).scene. The scene records the camera intrinsics,
// world_from_camera in its own frame and how it was levelled (Scene::levelling).
Scene scene_from_rgbd(const RgbdFrame& frame, const SceneFromCloudOptions& options);
// The same with the frame's own ground truth (scene_from_camera(frame, options, labels,
// family).scene): `labels` (e.g. from labels_from_mask or labels_from_background,
// core/cloud/reproject.h) travel with the depth pixels through the same levelling and
// reprojection, so the scene's `objects` are the frame's masks as the scene sees them. Throws
// xg::Error naming the sizes when the labels do not match the depth image, or for a label image
// of another type.
Scene scene_from_rgbd(const RgbdFrame& frame, const SceneFromCloudOptions& options,
                      const cv::Mat& labels, const std::string& family = "ground truth");

}  // namespace xg
