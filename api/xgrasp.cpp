// The C++ API (api/xgrasp/xgrasp.h) over core, the model, the simulator and viz: conversions
// between its plain types and xgrasp's own, and errors as xgrasp::Error.
#include "xgrasp/xgrasp.h"

#include <dlfcn.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <opencv2/imgproc.hpp>

#include "core/cloud/cloud_io.h"
#include "core/common/build_info.h"
#include "core/common/error.h"
#include "core/common/search_paths.h"
#include "core/formats/rgbd_files.h"
#include "core/gripper/atlas.h"
#include "core/io/image_io.h"
#include "core/label/labeler.h"
#include "core/label/rule.h"
#include "core/model/model.h"
#include "core/model/predictor.h"
#include "core/model/scene_net.h"
#include "core/scene/from_camera.h"
#include "core/scene/scene.h"
#include "core/scene/synthetic.h"
#include "core/sim/sim.h"
#include "loader/gripper_loader.h"
#include "viz/atlas_sheet.h"
#include "viz/grasp_overlay.h"
#include "viz/heatmap.h"

namespace fs = std::filesystem;

namespace xgrasp {

namespace {

// A Gripper, a Scene and a Predictor may be shared between threads (xgrasp.h, "Threads"): what
// they build or record after construction is guarded here.
struct GripperImpl {
  xg::GripperPtr gripper;
  // At the scene resolution, built (or read from the cache) once, by the first call that needs
  // it; the others wait for it.
  mutable std::once_flag atlas_once;
  mutable std::shared_ptr<const xg::Atlas> atlas;
};

struct SceneImpl {
  xg::Scene scene;                              // never changed after construction
  std::optional<xg::SyntheticScene> synthetic;  // for physics trials

  // The objects the last search prediction on this scene ran on (check_grasp's targets when the
  // scene has no ground truth), whichever thread made it.
  cv::Mat instances() const {
    std::lock_guard<std::mutex> lock(instances_mutex);
    return predicted_instances;
  }
  void set_instances(const cv::Mat& labels) {
    std::lock_guard<std::mutex> lock(instances_mutex);
    predicted_instances = labels;
  }

 private:
  mutable std::mutex instances_mutex;
  cv::Mat predicted_instances;
};

struct PredictorImpl {
  std::shared_ptr<xg::Predictor> predictor;
  std::shared_ptr<const xg::LiftHead> lift_head;  // search: the model's hold.json, when it has one
};

// Runs `body`, turning any exception into xgrasp::Error prefixed with the call's name.
template <typename Body>
auto guarded(const char* call, Body&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(std::string(call) + ": " + e.what());
  }
}

// Called inside guarded(), which names the call in the message.
const GripperImpl& impl_of(const Gripper& g) {
  if (!g.impl) xg::fail("the Gripper is empty (use Gripper::load)");
  return *static_cast<const GripperImpl*>(g.impl.get());
}
SceneImpl& impl_of(const Scene& s) {
  if (!s.impl) xg::fail("the Scene is empty (use a Scene:: constructor)");
  return *static_cast<SceneImpl*>(s.impl.get());
}

const xg::Atlas& atlas_of(const GripperImpl& g) {
  // An exception leaves the flag unset: the next call tries again.
  std::call_once(g.atlas_once, [&] {
    xg::AtlasOptions o;
    o.m_per_px = xg::kDefaultMetresPerPixel;
    g.atlas = std::make_shared<const xg::Atlas>(
        xg::Atlas::cached(*g.gripper, o, xg::cache_dir() + "/atlas"));
  });
  return *g.atlas;
}

Image to_image(const cv::Mat& m) {
  cv::Mat rgb;
  if (m.channels() == 3)
    cv::cvtColor(m, rgb, cv::COLOR_BGR2RGB);
  else if (m.channels() == 4)
    cv::cvtColor(m, rgb, cv::COLOR_BGRA2RGBA);
  else
    rgb = m;
  if (rgb.depth() != CV_8U) throw Error("to_image: not an 8-bit image");
  Image out;
  out.rows = rgb.rows;
  out.cols = rgb.cols;
  out.channels = rgb.channels();
  cv::Mat dense = rgb.isContinuous() ? rgb : rgb.clone();
  out.data.assign(dense.data, dense.data + dense.total() * dense.elemSize());
  return out;
}

cv::Mat to_bgr(const Image& img, const char* call) {
  if (img.rows <= 0 || img.cols <= 0 || img.channels != 3 ||
      img.data.size() != size_t(img.rows) * img.cols * 3)
    throw Error(std::string(call) + ": rgb must be rows x cols x 3 bytes, got " +
                std::to_string(img.rows) + " x " + std::to_string(img.cols) + " x " +
                std::to_string(img.channels) + " with " + std::to_string(img.data.size()) +
                " bytes");
  cv::Mat rgb(img.rows, img.cols, CV_8UC3, const_cast<uint8_t*>(img.data.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

FloatImage to_float_image(const cv::Mat& m) {
  FloatImage out;
  out.rows = m.rows;
  out.cols = m.cols;
  cv::Mat f;
  m.convertTo(f, CV_32F);
  out.data.assign(f.ptr<float>(), f.ptr<float>() + f.total());
  return out;
}

Eigen::Isometry3d to_isometry(const Transform& t, const char* call) {
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = t[size_t(r * 4 + c)];
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if (!m.allFinite() || (R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-4 ||
      R.determinant() < 0 || m.row(3).transpose() != Eigen::Vector4d(0, 0, 0, 1))
    throw Error(std::string(call) +
                ": table_from_camera must be a rigid transform (rotation, translation, last row "
                "0 0 0 1)");
  Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
  iso.linear() = R;
  iso.translation() = m.topRightCorner<3, 1>();
  return iso;
}

Pose to_pose(const xg::GraspPose& p) {
  Pose out;
  const Eigen::Quaterniond q = p.orientation();
  for (int k = 0; k < 3; ++k) {
    out.position_m[size_t(k)] = p.position[k];
    out.approach[size_t(k)] = p.approach[k];
    out.closing[size_t(k)] = p.closing[k];
  }
  out.orientation_xyzw = {q.x(), q.y(), q.z(), q.w()};
  return out;
}

Scene wrap_scene(xg::Scene scene, std::optional<xg::SyntheticScene> synthetic = std::nullopt) {
  auto impl = std::make_shared<SceneImpl>();
  impl->scene = std::move(scene);
  impl->synthetic = std::move(synthetic);
  Scene s;
  s.impl = impl;
  return s;
}

}  // namespace

std::string version() {
  return xg::build::kVersion;
}

std::string home() {
  // Found from this library's folder: lib/ of an install or of the build tree.
  Dl_info info{};
  std::error_code ec;
  std::string lib_dir;
  if (dladdr(reinterpret_cast<void*>(&home), &info) && info.dli_fname) {
    const fs::path lib = fs::canonical(info.dli_fname, ec);
    if (!ec) lib_dir = lib.parent_path().string();
  }
  return xg::find_home(lib_dir);
}

// ---- Gripper ----

Gripper Gripper::load(const std::string& name_or_path) {
  return guarded("Gripper::load", [&] {
    auto impl = std::make_shared<GripperImpl>();
    impl->gripper = xg::lua::load_gripper(name_or_path, home());
    Gripper g;
    g.impl = impl;
    return g;
  });
}
std::string Gripper::name() const {
  return guarded("Gripper::name", [&] { return impl_of(*this).gripper->name(); });
}
int Gripper::fingers() const {
  return guarded("Gripper::fingers", [&] { return impl_of(*this).gripper->finger_count(); });
}
double Gripper::min_width_m() const {
  return guarded("Gripper::min_width_m", [&] { return atlas_of(impl_of(*this)).w_min_m(); });
}
double Gripper::max_width_m() const {
  return guarded("Gripper::max_width_m", [&] { return atlas_of(impl_of(*this)).w_max_m(); });
}
int Gripper::atlas_size() const {
  return guarded("Gripper::atlas_size", [&] { return atlas_of(impl_of(*this)).size(); });
}
double Gripper::width_m(int j) const {
  return guarded("Gripper::width_m", [&] {
    if (j < 0 || j >= xg::kNumWidths)
      throw Error("width index " + std::to_string(j) + " is outside [0, 12)");
    return atlas_of(impl_of(*this)).width_m(j);
  });
}
double Gripper::angle_rad(int i) {
  return xg::Atlas::angle_deg(i) * M_PI / 180;
}

namespace {
Image bitmap_image(const xg::Bitmap& b) {
  return to_image(xg::bitmap_to_mat(b));
}
void check_action(int i, int j, const char* call) {
  if (i < 0 || i >= xg::kNumAngles || j < 0 || j >= xg::kNumWidths)
    throw Error(std::string(call) + ": action (" + std::to_string(i) + ", " + std::to_string(j) +
                ") is outside 72 angles x 12 widths");
}
}  // namespace

Image Gripper::atlas_mask(int i, int j) const {
  check_action(i, j, "Gripper::atlas_mask");
  return guarded("Gripper::atlas_mask",
                 [&] { return bitmap_image(atlas_of(impl_of(*this)).mask(i, j)); });
}
Image Gripper::atlas_path(int i, int j) const {
  check_action(i, j, "Gripper::atlas_path");
  return guarded("Gripper::atlas_path",
                 [&] { return bitmap_image(atlas_of(impl_of(*this)).path(i, j)); });
}
Image Gripper::atlas_sheet() const {
  return guarded("Gripper::atlas_sheet",
                 [&] { return to_image(xg::viz::atlas_sheet(atlas_of(impl_of(*this)))); });
}

// ---- Scene ----

namespace {

// The frame-to-scene options of `options`; errors name `what`.
xg::SceneFromCloudOptions scene_options(const SceneOptions& options, const std::string& what) {
  xg::SceneFromCloudOptions o;
  o.centre_xy = {options.centre_m[0], options.centre_m[1]};
  if (options.workspace == "auto") {
    o.workspace.mode = xg::WorkspaceMode::kAuto;
  } else if (options.workspace == "size") {
    o.workspace.mode = xg::WorkspaceMode::kSize;
    o.workspace.size_m = {options.size_m[0], options.size_m[1]};
  } else if (options.workspace != "default") {
    throw Error(what + ": workspace must be \"default\", \"size\" or \"auto\", got \"" +
                options.workspace + "\"");
  }
  return o;
}

xg::RgbdFrame to_frame(const Image& rgb, const FloatImage& depth, const Intrinsics& intrinsics,
                       const std::optional<Transform>& table_from_camera, const std::string& what) {
  xg::RgbdFrame frame;
  frame.rgb = to_bgr(rgb, what.c_str());
  if (depth.rows != rgb.rows || depth.cols != rgb.cols ||
      depth.data.size() != size_t(depth.rows) * depth.cols)
    throw Error(what + ": depth is " + std::to_string(depth.rows) + " x " +
                std::to_string(depth.cols) + " with " + std::to_string(depth.data.size()) +
                " values; rgb is " + std::to_string(rgb.rows) + " x " + std::to_string(rgb.cols));
  frame.depth =
      cv::Mat(depth.rows, depth.cols, CV_32F, const_cast<float*>(depth.data.data())).clone();
  frame.intrinsics = {intrinsics.fx, intrinsics.fy,    intrinsics.cx,
                      intrinsics.cy, intrinsics.width, intrinsics.height};
  if (table_from_camera) {
    frame.world_from_camera = to_isometry(*table_from_camera, what.c_str());
    frame.has_pose = true;
  }
  return frame;
}

}  // namespace

Scene Scene::from_rgbd(const Image& rgb, const FloatImage& depth, const Intrinsics& intrinsics,
                       const std::optional<Transform>& table_from_camera,
                       const SceneOptions& options) {
  return guarded("Scene::from_rgbd", [&] {
    const std::string what = "Scene::from_rgbd";
    const xg::RgbdFrame frame = to_frame(rgb, depth, intrinsics, table_from_camera, what);
    return wrap_scene(xg::scene_from_rgbd(frame, scene_options(options, what)));
  });
}

Scene Scene::from_rgbd(const RgbdFrame& frame, const SceneOptions& options) {
  return from_rgbd(frame.rgb, frame.depth, frame.intrinsics, frame.table_from_camera, options);
}

Scene Scene::from_views(const std::vector<RgbdFrame>& frames, const SceneOptions& options) {
  return guarded("Scene::from_views", [&] {
    const std::string what = "Scene::from_views";
    std::vector<xg::RgbdFrame> views;
    for (size_t k = 0; k < frames.size(); ++k)
      views.push_back(to_frame(frames[k].rgb, frames[k].depth, frames[k].intrinsics,
                               frames[k].table_from_camera,
                               what + ": view " + std::to_string(k + 1)));
    return wrap_scene(xg::scene_from_views(views, scene_options(options, what)).scene);
  });
}

RgbdFrame load_rgbd(const std::string& rgb_path, const std::string& depth_path,
                    const std::string& camera_json_path) {
  return guarded("load_rgbd", [&] {
    xg::RgbdFrame f = xg::load_rgbd(rgb_path, depth_path, camera_json_path);
    RgbdFrame out;
    out.rgb = to_image(f.rgb);
    out.depth = to_float_image(f.depth);
    const xg::CameraIntrinsics& k = f.intrinsics;
    out.intrinsics = {k.fx, k.fy, k.cx, k.cy, k.width, k.height};
    if (f.has_pose) {
      Transform t{};
      const Eigen::Matrix4d m = f.world_from_camera.matrix();
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) t[size_t(r * 4 + c)] = m(r, c);
      out.table_from_camera = t;
    }
    return out;
  });
}

Scene Scene::from_cloud(const Cloud& cloud, const SceneOptions& options) {
  return guarded("Scene::from_cloud", [&] {
    xg::PointCloud c;
    c.points.reserve(cloud.points.size());
    for (const auto& p : cloud.points) c.points.emplace_back(p[0], p[1], p[2]);
    if (!cloud.colors.empty()) {
      if (cloud.colors.size() != cloud.points.size())
        throw Error(std::to_string(cloud.colors.size()) + " colours for " +
                    std::to_string(cloud.points.size()) + " points");
      for (const auto& rgb : cloud.colors) c.colors.emplace_back(rgb[2], rgb[1], rgb[0]);
    }
    c.width = cloud.width > 0 ? cloud.width : int(cloud.points.size());
    c.height = cloud.height > 0 ? cloud.height : 1;
    c.validate("Scene::from_cloud");
    // A camera-frame cloud without a pose: levelled on its fitted support plane.
    xg::CameraCloudInfo info;
    info.segment = true;
    xg::FrameScene made =
        xg::scene_from_camera(c, scene_options(options, "Scene::from_cloud"), info);
    Scene s = wrap_scene(std::move(made.scene));
    // Segmented objects are what the rule checks against, not ground truth.
    impl_of(s).set_instances(made.segments);
    return s;
  });
}

Scene Scene::from_cloud_file(const std::string& path) {
  return guarded("Scene::from_cloud_file", [&] {
    xg::PointCloud c = xg::load_cloud(path);
    Cloud plain;
    plain.width = c.width;
    plain.height = c.height;
    for (const auto& p : c.points) plain.points.push_back({p.x(), p.y(), p.z()});
    for (const auto& b : c.colors) plain.colors.push_back({b[2], b[1], b[0]});
    return from_cloud(plain);
  });
}

Scene Scene::synthetic(uint64_t seed, int max_objects) {
  return guarded("Scene::synthetic", [&] {
    if (max_objects < 1 || max_objects > 20)
      throw Error("max_objects " + std::to_string(max_objects) + " is outside [1, 20]");
    xg::SyntheticSceneOptions o;
    o.seed = seed;
    o.max_objects = max_objects;
    o.split = xg::Split::Test;  // the objects no shipped network was trained on
    xg::SyntheticScene made = xg::generate_scene(o);
    xg::Scene scene = made.scene;
    return wrap_scene(std::move(scene), std::move(made));
  });
}

Scene Scene::load(const std::string& dir) {
  return guarded("Scene::load", [&] { return wrap_scene(xg::load_scene(dir)); });
}
void Scene::save(const std::string& dir) const {
  guarded("Scene::save", [&] {
    xg::save_scene(impl_of(*this).scene, dir);
    return 0;
  });
}
int Scene::rows() const {
  return guarded("Scene::rows", [&] { return impl_of(*this).scene.rows(); });
}
int Scene::cols() const {
  return guarded("Scene::cols", [&] { return impl_of(*this).scene.cols(); });
}
double Scene::metres_per_pixel() const {
  return guarded("Scene::metres_per_pixel", [&] { return impl_of(*this).scene.m_per_px; });
}
bool Scene::has_camera() const {
  return guarded("Scene::has_camera", [&] { return impl_of(*this).scene.camera.has_value(); });
}
bool Scene::has_ground_truth() const {
  return guarded("Scene::has_ground_truth",
                 [&] { return impl_of(*this).scene.has_ground_truth(); });
}
Image Scene::rgb() const {
  return guarded("Scene::rgb", [&] { return to_image(impl_of(*this).scene.rgb); });
}
FloatImage Scene::height() const {
  return guarded("Scene::height", [&] { return to_float_image(impl_of(*this).scene.height); });
}
std::string Scene::workspace() const {
  return guarded("Scene::workspace", [&] {
    const std::string& m = impl_of(*this).scene.workspace.method;
    return m == "grid" ? std::string("default") : m;
  });
}
std::array<double, 2> Scene::workspace_size_m() const {
  return guarded("Scene::workspace_size_m", [&] {
    const Eigen::Vector2d& v = impl_of(*this).scene.workspace.size_m;
    return std::array<double, 2>{v.x(), v.y()};
  });
}
std::array<double, 2> Scene::workspace_centre_m() const {
  return guarded("Scene::workspace_centre_m", [&] {
    const Eigen::Vector2d& v = impl_of(*this).scene.workspace.centre_xy;
    return std::array<double, 2>{v.x(), v.y()};
  });
}
int Scene::views() const {
  return guarded("Scene::views", [&] { return impl_of(*this).scene.workspace.views; });
}

// ---- Predictor ----

Predictor Predictor::load(const std::string& method, const std::string& model_dir) {
  return guarded("Predictor::load", [&] {
    auto impl = std::make_shared<PredictorImpl>();
    if (method == "truth") {
      impl->predictor = xg::make_truth_predictor();
    } else if (method == "search" || method == "awp") {
      std::string dir = model_dir;
      if (dir.empty()) {
        dir = xg::find_in_search_roots(
            home(), std::string("models/") + (method == "search" ? "scene" : "default"));
        if (dir.empty()) throw Error("no shipped model for method '" + method + "'");
      }
      impl->predictor = method == "search" ? xg::make_search_predictor(xg::SceneNet::load(dir))
                                           : xg::make_awp_predictor(xg::GraspModel::load(dir));
      if (method == "search") impl->lift_head = xg::lift_head_of_model(dir);
    } else {
      throw Error("unknown method '" + method + "' (search, awp or truth)");
    }
    Predictor p;
    p.impl = impl;
    return p;
  });
}

std::string Predictor::method() const {
  if (!impl) throw Error("Predictor::method: the Predictor is empty (use Predictor::load)");
  return static_cast<const PredictorImpl*>(impl.get())->predictor->method();
}

Prediction Predictor::predict(const Scene& scene, const Gripper& gripper,
                              const PredictOptions& options) const {
  return guarded("Predictor::predict", [&] {
    if (!impl) throw Error("the Predictor is empty (use Predictor::load)");
    if (options.top_k < 1 || options.top_k > 100)
      throw Error("top_k " + std::to_string(options.top_k) + " is outside [1, 100]");
    const PredictorImpl& pi = *static_cast<const PredictorImpl*>(impl.get());
    const xg::Predictor& p = *pi.predictor;
    SceneImpl& s = impl_of(scene);
    const xg::Atlas& atlas = atlas_of(impl_of(gripper));
    xg::PredictorOptions o;
    o.top_k = options.top_k;
    o.search.lift_head = pi.lift_head;
    std::shared_ptr<const xg::SceneAnalysis> analysis = p.analyse(s.scene);
    xg::PredictorResult r = p.predict(s.scene, *analysis, atlas, o);
    // What the search ran on (on a geometry fallback, the height segmentation's instances).
    if (!r.labels.empty())
      s.set_instances(r.labels);
    else if (!analysis->instances.empty())
      s.set_instances(analysis->instances);
    Prediction out;
    out.method = r.method;
    out.feasible = r.feasible;
    out.ms = r.total_ms;
    if (!r.heatmap.empty()) out.heatmap = to_float_image(r.heatmap);
    for (const xg::PredictedGrasp& g : r.grasps) {
      Grasp grasp;
      grasp.u = g.u;
      grasp.v = g.v;
      grasp.angle_index = g.angle_index;
      grasp.width_index = g.width_index;
      grasp.angle_rad = Gripper::angle_rad(g.angle_index);
      grasp.width_m = atlas.width_m(g.width_index);
      grasp.score = g.score;
      grasp.lift_confidence = g.lift;
      const xg::GraspPose world = xg::grasp_pose_world(s.scene, g.u, g.v, grasp.angle_rad);
      grasp.pose_table = to_pose(world);
      if (s.scene.camera)
        grasp.pose_camera = to_pose(xg::transform_pose(s.scene.world_from_camera.inverse(), world));
      out.grasps.push_back(grasp);
    }
    return out;
  });
}

// ---- Rule and physics ----

RuleCheck check_grasp(const Scene& scene, const Gripper& gripper, const Grasp& grasp) {
  return guarded("check_grasp", [&] {
    check_action(grasp.angle_index, grasp.width_index, "check_grasp");
    SceneImpl& s = impl_of(scene);
    const cv::Mat labels = s.scene.has_ground_truth() ? s.scene.objects : s.instances();
    if (labels.empty())
      throw Error("the scene has no ground-truth objects and no prediction yet to check against");
    if (grasp.u < 0 || grasp.v < 0 || grasp.u >= labels.cols || grasp.v >= labels.rows)
      throw Error("point (" + std::to_string(grasp.u) + ", " + std::to_string(grasp.v) +
                  ") is outside the scene");
    auto rule = xg::cached_rule_atlas(atlas_of(impl_of(gripper)));
    // The target as the labeller and rule:check take it: the object under the point, else the
    // nearest one (core/label/labeler.h).
    const std::vector<xg::GraspPoint> points = xg::assign_targets(labels, {{grasp.u, grasp.v}});
    RuleCheck out;
    if (points.empty() || points[0].target == 0) return out;
    out.target = points[0].target;
    const xg::ActionSet feasible = xg::label_points(*rule, labels, points, 1).front();
    out.feasible_actions = feasible.count();
    out.feasible = feasible.test(grasp.angle_index, grasp.width_index);
    out.quality = xg::action_quality(feasible, grasp.angle_index, grasp.width_index);
    return out;
  });
}

TrialResult run_trial(const Scene& scene, const Gripper& gripper, const Grasp& grasp) {
  return guarded("run_trial", [&] {
    check_action(grasp.angle_index, grasp.width_index, "run_trial");
    SceneImpl& s = impl_of(scene);
    const xg::Gripper& g = *impl_of(gripper).gripper;
    xg::SimWorld world = s.synthetic ? xg::sim_world(*s.synthetic) : xg::rebuild_sim_world(s.scene);
    xg::SimResult r = xg::run_trial(
        world, g, xg::sim_grasp(g, grasp.u, grasp.v, grasp.angle_index, grasp.width_index),
        xg::SimOptions{});
    TrialResult out;
    out.success = r.success;
    out.outcome = r.outcome;
    out.lift_m = r.lift_m;
    out.fingers_touching = r.fingers_touching;
    return out;
  });
}

// ---- Pictures ----

Image draw_grasp(const Scene& scene, const Gripper& gripper, const Prediction& prediction,
                 int rank) {
  return guarded("draw_grasp", [&] {
    const SceneImpl& s = impl_of(scene);
    if (rank < 0 || size_t(rank) >= prediction.grasps.size())
      throw Error("rank " + std::to_string(rank) + " but the prediction has " +
                  std::to_string(prediction.grasps.size()) + " grasps");
    const Grasp& g = prediction.grasps[size_t(rank)];
    cv::Mat heat;
    if (!prediction.heatmap.data.empty())
      heat = cv::Mat(prediction.heatmap.rows, prediction.heatmap.cols, CV_32F,
                     const_cast<float*>(prediction.heatmap.data.data()))
                 .clone();
    xg::viz::OverlayOptions o;
    o.caption = impl_of(gripper).gripper->name() + "  " + prediction.method + "  score " +
                std::to_string(g.score).substr(0, 5);
    for (size_t k = 0; k < prediction.grasps.size(); ++k)
      if (k != size_t(rank))
        o.others.push_back({prediction.grasps[k].u, prediction.grasps[k].v,
                            prediction.grasps[k].angle_index, prediction.grasps[k].width_index});
    return to_image(xg::viz::grasp_overlay(s.scene, atlas_of(impl_of(gripper)),
                                           {g.u, g.v, g.angle_index, g.width_index}, heat, o));
  });
}

Image draw_heatmap(const Scene& scene, const Prediction& prediction) {
  return guarded("draw_heatmap", [&] {
    const SceneImpl& s = impl_of(scene);
    if (prediction.heatmap.data.empty()) throw Error("the prediction has no heatmap");
    cv::Mat heat(prediction.heatmap.rows, prediction.heatmap.cols, CV_32F,
                 const_cast<float*>(prediction.heatmap.data.data()));
    xg::viz::HeatmapOptions o;
    o.label = "grasp-point prior";
    return to_image(xg::viz::heatmap_overlay(heat.clone(), s.scene.rgb, o));
  });
}

void save_png(const Image& image, const std::string& path) {
  guarded("save_png", [&] {
    if (image.channels != 1 && image.channels != 3 && image.channels != 4)
      throw Error("an image has 1, 3 or 4 channels, got " + std::to_string(image.channels));
    if (image.rows <= 0 || image.cols <= 0 ||
        image.data.size() != size_t(image.rows) * image.cols * image.channels)
      throw Error("image data does not match its size");
    cv::Mat m(image.rows, image.cols, CV_8UC(image.channels),
              const_cast<uint8_t*>(image.data.data()));
    cv::Mat bgr;
    if (image.channels == 3)
      cv::cvtColor(m, bgr, cv::COLOR_RGB2BGR);
    else if (image.channels == 4)
      cv::cvtColor(m, bgr, cv::COLOR_RGBA2BGRA);
    else
      bgr = m;
    xg::save_image(bgr, path);
    return 0;
  });
}

}  // namespace xgrasp
