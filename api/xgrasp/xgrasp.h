#pragma once
// xgrasp's C++ API for robot code: one header, standard types only (no OpenCV, Eigen, PCL or
// LibTorch in it), linked as xgrasp::xgrasp (find_package(xgrasp)). The same calls back the
// Python module (`import xgrasp`).
//
//   xgrasp::Gripper gripper = xgrasp::Gripper::load("robotiq_2f_85-urdf");
//   xgrasp::Scene scene = xgrasp::Scene::from_rgbd(rgb, depth, intrinsics);
//   xgrasp::Predictor predictor = xgrasp::Predictor::load();      // the shipped default
//   xgrasp::Prediction p = predictor.predict(scene, gripper);     // top-k, best first
//   if (p.feasible) move_to(p.grasps[0].pose_table);               // metres, quaternion
//
// Units: metres, radians, pixels (u right, v down). Frames (docs/guide-your-camera.md): the table
// frame follows ROS REP 103 (x forward, y left, z up; the support plane is z = 0); the camera
// frame is the optical frame (x right, y down, z forward). The gripper frame of a pose: origin at
// the grasp centre on the object's top surface, +z the approach (from the palm towards the
// object), +x the closing direction (the gripper's +x in its spec), +y = z × x.
//
// Errors: every call throws xgrasp::Error (a std::runtime_error) whose message names the call and
// the bad value or file.
//
// Threads: a Predictor, a Gripper and a Scene may each be shared between threads, and any number
// of threads may call predict, check_grasp, run_trial, draw_grasp and draw_heatmap at once on any
// mix of them: a shared Predictor, Gripper or Scene gives each thread what it gives one thread
// alone (tests/api/test_api.cpp "Threads"). These objects are handles (copies share one object);
// what they build after construction (a gripper's atlas on first use, a scene's last predicted
// objects) is built under a lock. The plain values (Image, FloatImage, Cloud, RgbdFrame, Grasp,
// Prediction, the options) are ordinary structs: share them read-only, or give each thread its
// own. Assigning to a handle (`scene = Scene::load(...)`) while another thread uses that same
// variable is a race like any other; copy the handle into the thread instead. The inference
// threads of one predict call come from one process-wide pool (LibTorch's and OpenMP's), so
// calls in parallel share the cores rather than each taking all of them.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace xgrasp {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The library's version ("0.1.0") and the folder its scripts, grippers and models come from.
std::string version();
std::string home();

// An 8-bit image, row-major, channels interleaved; colour images are RGB (not BGR).
struct Image {
  int rows = 0, cols = 0, channels = 0;
  std::vector<uint8_t> data;  // rows * cols * channels
};
// A float image (depth or height, metres; 0 = missing).
struct FloatImage {
  int rows = 0, cols = 0;
  std::vector<float> data;  // rows * cols
};

// Pinhole intrinsics in pixels (OpenCV convention).
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;
};

// A rigid transform as a row-major 4 x 4 matrix (the last row 0 0 0 1).
using Transform = std::array<double, 16>;

// A point cloud in the camera frame (metres); colours RGB, empty or one per point. An organised
// cloud sets width and height (width * height points, NaN for missing ones).
struct Cloud {
  std::vector<std::array<float, 3>> points;
  std::vector<std::array<uint8_t, 3>> colors;
  int width = 0, height = 1;
};

// A capture from a camera: what Scene::from_rgbd takes.
struct RgbdFrame {
  Image rgb;         // RGB
  FloatImage depth;  // metres along the optical axis, 0 = missing
  Intrinsics intrinsics;
  std::optional<Transform> table_from_camera;
};
// Reads a capture from files: colour (PNG/JPEG, "" for none: grey), depth (16-bit PNG scaled by
// the camera file's depth_scale, or float TIFF in metres) and the camera JSON
// (docs/guide-your-camera.md: fx, fy, cx, cy, width, height, depth_scale, world_from_camera).
RgbdFrame load_rgbd(const std::string& rgb_path, const std::string& depth_path,
                    const std::string& camera_json_path);

// A 6-D gripper pose in one frame.
struct Pose {
  std::array<double, 3> position_m{};
  std::array<double, 4> orientation_xyzw{0, 0, 0, 1};
  std::array<double, 3> approach{0, 0, -1};  // the gripper's +z
  std::array<double, 3> closing{1, 0, 0};    // the gripper's +x
};

// Shared between threads: yes (its atlas is built once, by the first call that needs it).
struct Gripper {
  // A shipped gripper by name ($XGRASP_PATH, ~/.config/xgrasp and the shipped ones are searched:
  // docs/install.md), or the path of a spec (.lua) or URDF sidecar (.lua with a `urdf` field).
  // The gripper is checked as `xgrasp gripper check` checks it; errors refuse it.
  static Gripper load(const std::string& name_or_path);
  std::string name() const;
  int fingers() const;
  double min_width_m() const;
  double max_width_m() const;
  // Its two-channel representation at the scene resolution (1.5 mm/px), from the atlas cache:
  // the fingertip mask and the closing path of action (angle index i in [0, 72), width index j in
  // [0, 12)) as size x size 0/255 images centred on the grasp point.
  int atlas_size() const;
  Image atlas_mask(int angle_index, int width_index) const;
  Image atlas_path(int angle_index, int width_index) const;
  // The opening of width index j, metres, and the angle of index i, radians (5° steps).
  double width_m(int width_index) const;
  static double angle_rad(int angle_index);
  // The atlas's contact sheet (the picture `xgrasp atlas` saves).
  Image atlas_sheet() const;

  std::shared_ptr<const void> impl;
};

// How much of the table a camera scene covers; the resolution stays 1.5 mm per pixel.
struct SceneOptions {
  // "default": 224 x 224 pixels centred on centre_m; "size": size_m (x, y extent, metres)
  // centred on centre_m; "auto": fitted to the measured support region after levelling (the
  // points within 10 mm of the table, for a bin its floor inside the walls; centre_m unused).
  // A side beyond 4096 pixels (6.1 m) or under 32 is an error.
  std::string workspace = "default";
  std::array<double, 2> size_m{0, 0};
  std::array<double, 2> centre_m{0, 0};  // table frame x, y of the scene centre, metres
};

// Shared between threads: yes. Its images never change after construction; only the objects of
// its last prediction (what check_grasp judges on a scene without ground truth) are replaced by
// each predict, under a lock: with several threads predicting on one camera scene, check_grasp
// judges against whichever prediction finished last.
struct Scene {
  // RGB (8-bit RGB, H x W) + depth (metres along the optical axis, H x W, 0 = missing) +
  // intrinsics, optionally the camera's pose in the table frame (table_from_camera); without it
  // the support plane is fitted. The scene is the canonical top-down view at 1.5 mm per pixel:
  // by default 224 x 224 pixels centred on the table frame's origin (with a fitted plane: where
  // the optical axis meets it), else the workspace of `options`.
  static Scene from_rgbd(const Image& rgb, const FloatImage& depth, const Intrinsics& intrinsics,
                         const std::optional<Transform>& table_from_camera = std::nullopt,
                         const SceneOptions& options = {});
  static Scene from_rgbd(const RgbdFrame& frame, const SceneOptions& options = {});
  // Several cameras, one scene: each frame (every one with its table_from_camera, in one table
  // frame, when there are several) levelled on its own floor, the height map the highest surface
  // any camera measured per pixel, coloured by that camera, valid where any camera measured.
  // workspace "auto" covers the union of the views' support regions. One frame is from_rgbd.
  static Scene from_views(const std::vector<RgbdFrame>& frames, const SceneOptions& options = {});
  // A cloud in the camera frame (the support plane is fitted), and the same from a .pcd or .ply
  // file. The objects are segmented from the cloud (Euclidean clusters above the plane).
  static Scene from_cloud(const Cloud& cloud, const SceneOptions& options = {});
  static Scene from_cloud_file(const std::string& path);
  // A procedural scene of test objects (as `xgrasp scene --synthetic` makes), with ground truth
  // and physics.
  static Scene synthetic(uint64_t seed, int max_objects = 3);
  // A scene folder (`xgrasp scene` writes them), and writing one.
  static Scene load(const std::string& dir);
  void save(const std::string& dir) const;

  int rows() const;
  int cols() const;
  double metres_per_pixel() const;
  bool has_camera() const;
  bool has_ground_truth() const;
  Image rgb() const;
  FloatImage height() const;  // metres above the table
  // What a camera scene covers: "default", "size" or "auto" ("" when not made from a camera),
  // its x, y extent and its centre in the table frame (metres; the scene frame's origin), and
  // the cameras fused into it.
  std::string workspace() const;
  std::array<double, 2> workspace_size_m() const;
  std::array<double, 2> workspace_centre_m() const;
  int views() const;

  std::shared_ptr<void> impl;
};

struct Grasp {
  int u = 0, v = 0;  // scene pixel of the grasp centre
  int angle_index = 0, width_index = 0;
  double angle_rad = 0;  // in the image, from u towards -v (counter-clockwise as seen)
  double width_m = 0;    // the opening the fingers start from
  double score = 0;      // what the grasps are ranked by
  // search with a model that has a lift confidence (MODEL/hold.json, the shipped one does): the
  // calibrated chance that the grasp lifts and holds the object in MuJoCo, [0, 1]; -1: none
  double lift_confidence = -1;
  Pose pose_table;
  std::optional<Pose> pose_camera;  // when the scene has a camera
};

struct Prediction {
  std::string method;
  bool feasible = false;      // false: no action passes the rule on the predicted objects
  std::vector<Grasp> grasps;  // best first; empty when !feasible
  FloatImage heatmap;         // the grasp-point prior, [0, 1], scene size
  double ms = 0;
};

struct PredictOptions {
  int top_k = 5;
};

// Shared between threads: yes. predict is const and keeps nothing between calls but caches
// guarded by locks (the scene network's folded weights, the AWP's per-gripper embeddings, the
// rule's per-gripper tables); the networks run in inference mode.
class Predictor {
 public:
  // "search" (default: the scene network + the exact rule search with the gripper's own atlas),
  // "awp" (the paper's GPP + AWP) or "truth" (the search on the true masks). `model_dir` empty:
  // the shipped model of the method.
  static Predictor load(const std::string& method = "search", const std::string& model_dir = "");
  std::string method() const;
  Prediction predict(const Scene& scene, const Gripper& gripper,
                     const PredictOptions& options = {}) const;

  std::shared_ptr<const void> impl;
};

// The graspability rule for one action: R1 (no collision), R2 (every finger reaches the target),
// R3 (stable). On the scene's ground-truth objects, else on the objects the last prediction on
// this scene found.
struct RuleCheck {
  bool feasible = false;
  double quality = 0;        // among the point's feasible actions (0 when infeasible)
  int feasible_actions = 0;  // of the 864 at that point
  int target = 0;  // the object the rule judges: the one under the point, else the nearest
                   // (0: the scene has none)
};
RuleCheck check_grasp(const Scene& scene, const Gripper& gripper, const Grasp& grasp);

// A physics trial in MuJoCo: the gripper descends, closes, lifts and shakes. Needs a synthetic
// scene (its objects' geometry and poses).
struct TrialResult {
  bool success = false;
  std::string outcome;  // "held", "not touched", "slipped during lift", "dropped in shake"
  double lift_m = 0;
  int fingers_touching = 0;
};
TrialResult run_trial(const Scene& scene, const Gripper& gripper, const Grasp& grasp);

// The pictures `xgrasp predict` saves: the scene with the grasp's fingertip mask (red) and
// closing path (blue), beside the heatmap; and the heatmap alone over the scene.
Image draw_grasp(const Scene& scene, const Gripper& gripper, const Prediction& prediction,
                 int rank = 0);
Image draw_heatmap(const Scene& scene, const Prediction& prediction);
// Writes an Image as PNG (atomically).
void save_png(const Image& image, const std::string& path);

}  // namespace xgrasp
