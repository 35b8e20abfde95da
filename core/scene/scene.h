#pragma once
// Scene: the canonical top-down view of a workspace that every model and rule works on.
//
// World (table) frame: z up, the support plane at z = 0. The scene image is an orthographic view
// from above on the grid grid() (core/scene/grid.h: its size is the images', its resolution
// `m_per_px`, its centre the world origin): pixel (u, v) (u right, v down) shows world point
//   x = (u - (cols - 1) / 2) * m_per_px,   y = ((rows - 1) / 2 - v) * m_per_px,
// so image up is world +y. `height` is z of the top surface (metres, >= 0 on the table). Camera
// frames and clouds become scenes through core/scene/from_camera.h.
#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

#include "core/common/bitmap.h"
#include "core/gripper/atlas.h"
#include "core/scene/camera.h"
#include "core/scene/grid.h"

namespace xg {

// Ground truth for one object (synthetic scenes and datasets that label objects).
struct SceneObject {
  int label = 0;         // value in Scene::objects
  std::string family;    // "box", "mug", "mesh:NAME", ...
  bool complex = false;  // the paper reports simple and complex objects apart
  uint64_t seed = 0;     // the seed that generated it (0 when not procedural)
};

// How a camera scene was levelled (docs/design.md "Real cameras": heights are measured above the
// support plane). Recorded by the frame-to-scene pipeline (core/scene/from_camera.h), saved in
// scene.json.
struct SceneLevelling {
  // "pose": the frame's world_from_camera as given (the floor fitted in its frame agrees within
  // the tolerance, or no floor could be trusted: see `warning`); "pose+plane": the given pose
  // re-levelled onto the floor fitted in its world frame (tilted about the canvas centre and
  // shifted in z; the canvas stays centred where the pose put it); "plane": no pose, the world
  // frame is the fitted support plane; "" when the scene was not levelled from a camera
  // (synthetic, Jacquard) or the record is unknown (scene folders written before it existed).
  std::string method;
  bool floor_found = false;  // a floor was fitted in the pose's world frame and trusted
  // The fitted floor in the pose's world frame, before any correction: its height (metres) at the
  // canvas centre (the correction lowers everything by this) and the angle (radians) between its
  // normal and the pose's z. Zero unless floor_found.
  double floor_offset_m = 0;
  double floor_tilt_rad = 0;
  // Why the pose was kept although a floor was sought ("" when nothing to say): no floor found,
  // or the plane found is too far from the pose's z = 0 to be the floor.
  std::string warning;
};

// Which part of the world a camera scene covers and how that was chosen (core/scene/from_camera.h
// WorkspaceOptions). Recorded by the frame-to-scene pipeline, saved in scene.json.
struct SceneWorkspace {
  // "grid": the grid as asked (a size in pixels, the default 224 px square); "size": a size asked
  // in metres; "auto": fitted to the measured support region; "" when the scene was not made from
  // a camera or the record is unknown.
  std::string method;
  // The scene centre in the input's world frame (the scene's own frame has its origin there) and
  // the covered extent along x and y (cols and rows times m_per_px), metres.
  Eigen::Vector2d centre_xy = Eigen::Vector2d::Zero();
  Eigen::Vector2d size_m = Eigen::Vector2d::Zero();
  int support_px = 0;  // "auto": the scene pixels the support region occupied
  int views = 1;       // the camera views fused into the scene
  // Fused views (views > 1): how each view was levelled with its own pose, in view order.
  std::vector<SceneLevelling> view_levelling;
};

struct Scene {
  double m_per_px = kDefaultMetresPerPixel;
  cv::Mat rgb;      // CV_8UC3 BGR
  cv::Mat height;   // CV_32F metres above the support plane
  cv::Mat valid;    // CV_8U: 255 where height is measured, 0 where unknown
  cv::Mat objects;  // CV_16U instance labels (0 = none); empty when there is no ground truth
  std::vector<SceneObject> object_info;
  std::string source;  // "synthetic", "jacquard", "cornell", "rgbd", "cloud"
  std::string name;    // identifier, e.g. "scene-000042"
  // The camera the scene came from, when known (for grasp poses in the camera frame).
  std::optional<CameraIntrinsics> camera;
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  SceneLevelling levelling;  // how the camera input was levelled (empty method: not recorded)
  SceneWorkspace workspace;  // what the camera scene covers (empty method: not recorded)

  int rows() const { return rgb.rows; }
  int cols() const { return rgb.cols; }
  // The scene's pixel grid: rows() x cols() at m_per_px, centred on the world origin.
  SceneGrid grid() const { return {rows(), cols(), m_per_px, Eigen::Vector2d::Zero()}; }
  bool has_ground_truth() const { return !objects.empty(); }
  // Bitmap of one object's pixels (label k), or of all objects when k == 0.
  Bitmap object_mask(int label = 0) const;
  // World point (x, y) in metres of pixel (u, v), and back (continuous pixel coordinates):
  // grid().pixel_to_world, grid().world_to_pixel.
  Eigen::Vector2d pixel_to_world(double u, double v) const { return grid().pixel_to_world(u, v); }
  Eigen::Vector2d world_to_pixel(double x, double y) const { return grid().world_to_pixel(x, y); }
  // Throws xg::Error naming `what` when sizes or types disagree or the resolution is bad.
  void validate(const std::string& what) const;
};

// A top-down grasp as a pose: where the gripper centre goes and how it is turned. Directions are
// unit vectors; the position is in metres.
//
// The gripper frame (right-handed, as a motion planner takes it): origin at `position`, +z along
// `approach` (from the palm towards the object), +x along `closing` (the gripper's +x in its spec,
// the direction the atlas's angle θ turns), +y = z × x. orientation() is that frame's rotation
// in the frame the pose is expressed in (table: ROS REP 103 axes, z up; camera: the optical frame,
// z forward, x right, y down).
struct GraspPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d approach = -Eigen::Vector3d::UnitZ();  // the fingers move along this
  Eigen::Vector3d closing = Eigen::Vector3d::UnitX();    // the gripper's +x (the atlas's θ)
  Eigen::Quaterniond orientation() const;
};
// The grasp at scene pixel (u, v) and angle θ (radians, from image right towards image up), in
// the scene's world frame (Scene::pixel_to_world, z up from the support plane): the position is
// the surface under the grasp centre (its height, 0 where unknown), the approach straight down.
GraspPose grasp_pose_world(const Scene& scene, double u, double v, double theta_rad);
// The same pose in another frame: `to_from_world` * pose.
GraspPose transform_pose(const Eigen::Isometry3d& to_from_world, const GraspPose& pose);

// A scene folder: rgb.png, height.tiff (float32 metres), valid.png, objects.png (16-bit, when
// ground truth exists) and scene.json (resolution, size, source, objects, camera, and the
// levelling when recorded: {method, floor_found, floor_offset_mm, floor_tilt_deg, warning}; a
// folder without it loads with an empty record; the workspace when recorded: {method, width_mm,
// height_mm, width_px, height_px, centre_mm = [x, y], support_px, views, view_levelling}). Written
// into a temporary folder and renamed, so a folder either is complete or does not exist.
void save_scene(const Scene& scene, const std::string& dir);
// Throws xg::Error naming the file and the problem (missing file, wrong size, bad JSON, NaN).
Scene load_scene(const std::string& dir);

}  // namespace xg
