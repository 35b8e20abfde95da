#include "core/scene/scene.h"
#include "core/io/image_codec.h"

#include <unistd.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>

#include "core/common/error.h"
#include "core/common/path_gate.h"
#include "core/io/atomic_file.h"
#include "core/io/image_io.h"
#include "core/io/json_int.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace xg {

void CameraIntrinsics::validate(const std::string& what) const {
  // A focal length above 1e6 px (a 0.06 degree field of view) or a principal point more than an
  // image away from the image is no camera: the reprojection degenerates.
  if (!(std::isfinite(fx) && fx > 0 && fx <= 1e6) || !(std::isfinite(fy) && fy > 0 && fy <= 1e6))
    fail(what, ": focal lengths must be in (0, 1e6] px, got fx=", fx, " fy=", fy);
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    fail(what, ": image size must be positive, got ", width, " x ", height);
  if (!(std::isfinite(cx) && cx >= -width && cx <= 2.0 * width) ||
      !(std::isfinite(cy) && cy >= -height && cy <= 2.0 * height))
    fail(what, ": principal point must lie within one image size of the ", width, " x ", height,
         " image, got cx=", cx, " cy=", cy);
}

Bitmap Scene::object_mask(int label) const {
  Bitmap out(cols(), rows());
  if (objects.empty()) return out;
  for (int v = 0; v < objects.rows; ++v) {
    const uint16_t* row = objects.ptr<uint16_t>(v);
    for (int u = 0; u < objects.cols; ++u)
      if (label == 0 ? row[u] != 0 : row[u] == label) out.set(u, v);
  }
  return out;
}

GraspPose grasp_pose_world(const Scene& scene, double u, double v, double theta) {
  GraspPose p;
  const Eigen::Vector2d xy = scene.pixel_to_world(u, v);
  const int iu = int(std::lround(u)), iv = int(std::lround(v));
  double z = 0;
  if (iu >= 0 && iv >= 0 && iu < scene.cols() && iv < scene.rows() &&
      scene.valid.at<uint8_t>(iv, iu))
    z = scene.height.at<float>(iv, iu);
  p.position = {xy.x(), xy.y(), z};
  p.closing = {std::cos(theta), std::sin(theta), 0};
  return p;
}

Eigen::Quaterniond GraspPose::orientation() const {
  Eigen::Matrix3d r;
  const Eigen::Vector3d z = approach.normalized();
  const Eigen::Vector3d x = (closing - closing.dot(z) * z).normalized();  // exactly orthogonal
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return Eigen::Quaterniond(r).normalized();
}

GraspPose transform_pose(const Eigen::Isometry3d& to_from_world, const GraspPose& pose) {
  GraspPose out;
  out.position = to_from_world * pose.position;
  out.approach = to_from_world.linear() * pose.approach;
  out.closing = to_from_world.linear() * pose.closing;
  return out;
}

void Scene::validate(const std::string& what) const {
  SceneGrid::validate_resolution(m_per_px, what);
  if (rgb.empty() || rgb.type() != CV_8UC3) fail(what, ": rgb must be a non-empty 8-bit BGR image");
  if (height.size() != rgb.size() || height.type() != CV_32F)
    fail(what, ": height must be float32 of size ", rgb.cols, " x ", rgb.rows, ", got ",
         height.cols, " x ", height.rows);
  if (valid.size() != rgb.size() || valid.type() != CV_8U)
    fail(what, ": valid must be 8-bit of size ", rgb.cols, " x ", rgb.rows);
  if (!objects.empty() && (objects.size() != rgb.size() || objects.type() != CV_16U))
    fail(what, ": objects must be 16-bit labels of size ", rgb.cols, " x ", rgb.rows);
  for (int v = 0; v < height.rows; ++v) {
    const float* h = height.ptr<float>(v);
    const uint8_t* ok = valid.ptr<uint8_t>(v);
    for (int u = 0; u < height.cols; ++u)
      if (ok[u] && !(std::abs(h[u]) <= 100))  // a byte flipped in a float: 1e38 m
        fail(what, ": height at pixel (", u, ", ", v, ") is ", h[u],
             " m (not within 100 m of the table) but marked valid");
  }
}

namespace {

constexpr int kSceneFormatVersion = 1;

void write_image(const cv::Mat& m, const fs::path& p) {
  std::vector<uchar> bytes;
  if (!xg::encode_image_bytes(p.extension().string(), m, bytes))
    fail("save_scene: cannot encode ", p.string());
  write_file_atomic(p.string(), std::string(bytes.begin(), bytes.end()));
}

cv::Mat read_image(const fs::path& p, int flags, const std::string& what) {
  if (!fs::exists(p)) fail(what, ": '", p.string(), "' is missing");
  std::string bytes = read_file(p.string(), what);
  cv::Mat m = xg::decode_image_bytes(cv::Mat(1, int(bytes.size()), CV_8U, bytes.data()), flags);
  if (m.empty()) fail(what, ": '", p.string(), "' is not a readable image");
  return m;
}

json levelling_json(const SceneLevelling& l) {
  json j = {{"method", l.method},
            {"floor_found", l.floor_found},
            {"floor_offset_mm", l.floor_offset_m * 1000},
            {"floor_tilt_deg", l.floor_tilt_rad * 180 / M_PI}};
  if (!l.warning.empty()) j["warning"] = l.warning;
  return j;
}

SceneLevelling levelling_of(const json& l, const std::string& what) {
  SceneLevelling out;
  out.method = l.at("method").get<std::string>();
  out.floor_found = l.value("floor_found", false);
  out.floor_offset_m = l.value("floor_offset_mm", 0.0) / 1000;
  out.floor_tilt_rad = l.value("floor_tilt_deg", 0.0) * M_PI / 180;
  out.warning = l.value("warning", "");
  if (!std::isfinite(out.floor_offset_m) || !std::isfinite(out.floor_tilt_rad))
    fail(what, ": scene.json: levelling offsets must be finite");
  return out;
}

}  // namespace

void save_scene(const Scene& scene, const std::string& dir) {
  gate_write(dir, "save_scene");
  scene.validate("save_scene '" + dir + "'");
  TempDir folder(dir, "save_scene");
  const fs::path tmp = folder.path();
  folder.fill([&] {
    write_image(scene.rgb, tmp / "rgb.png");
    write_image(scene.height, tmp / "height.tiff");
    write_image(scene.valid, tmp / "valid.png");
    if (scene.has_ground_truth()) write_image(scene.objects, tmp / "objects.png");
  });
  json j;
  j["format"] = "xgrasp-scene";
  j["version"] = kSceneFormatVersion;
  j["name"] = scene.name;
  j["source"] = scene.source;
  j["mm_per_px"] = scene.m_per_px * 1000;
  j["width_px"] = scene.cols();
  j["height_px"] = scene.rows();
  j["objects"] = json::array();
  for (const SceneObject& o : scene.object_info)
    j["objects"].push_back(
        {{"label", o.label}, {"family", o.family}, {"complex", o.complex}, {"seed", o.seed}});
  if (scene.camera) {
    const auto& k = *scene.camera;
    json pose = json::array();
    const Eigen::Matrix4d m = scene.world_from_camera.matrix();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) pose.push_back(m(r, c));
    j["camera"] = {{"fx", k.fx},
                   {"fy", k.fy},
                   {"cx", k.cx},
                   {"cy", k.cy},
                   {"width", k.width},
                   {"height", k.height},
                   {"world_from_camera", pose}};
  }
  if (!scene.levelling.method.empty()) j["levelling"] = levelling_json(scene.levelling);
  if (!scene.workspace.method.empty()) {
    const SceneWorkspace& w = scene.workspace;
    j["workspace"] = {{"method", w.method},
                      {"width_mm", w.size_m.x() * 1000},
                      {"height_mm", w.size_m.y() * 1000},
                      {"width_px", scene.cols()},
                      {"height_px", scene.rows()},
                      {"centre_mm", {w.centre_xy.x() * 1000, w.centre_xy.y() * 1000}},
                      {"views", w.views}};
    if (w.method == "auto") j["workspace"]["support_px"] = w.support_px;
    if (!w.view_levelling.empty()) {
      j["workspace"]["view_levelling"] = json::array();
      for (const SceneLevelling& l : w.view_levelling)
        j["workspace"]["view_levelling"].push_back(levelling_json(l));
    }
  }
  folder.fill([&] { write_file_atomic((tmp / "scene.json").string(), j.dump(2) + "\n"); });
  folder.commit();
}

Scene load_scene(const std::string& dir) {
  const std::string what = "load_scene '" + dir + "'";
  fs::path d(dir);
  if (!fs::is_directory(d)) fail(what, ": not a folder");
  json j;
  try {
    j = json::parse(read_file((d / "scene.json").string(), what));
  } catch (const json::exception& e) {
    fail(what, ": scene.json is not valid JSON: ", e.what());
  }
  Scene s;
  try {
    if (j.value("format", "") != "xgrasp-scene") fail(what, ": scene.json is not an xgrasp scene");
    int version = json_int<int>(j.at("version"));
    if (version != kSceneFormatVersion)
      fail(what, ": scene format version ", version, ", expected ", kSceneFormatVersion);
    s.m_per_px = j.at("mm_per_px").get<double>() / 1000;
    s.name = j.value("name", "");
    s.source = j.value("source", "");
    for (const auto& o : j.value("objects", json::array()))
      s.object_info.push_back({json_int<int>(o.at("label")), o.at("family").get<std::string>(),
                               o.value("complex", false), json_int_or(o, "seed", uint64_t(0))});
    if (j.contains("camera")) {
      const auto& c = j["camera"];
      CameraIntrinsics k{c.at("fx"),
                         c.at("fy"),
                         c.at("cx"),
                         c.at("cy"),
                         json_int<int>(c.at("width")),
                         json_int<int>(c.at("height"))};
      k.validate(what + " camera");
      s.camera = k;
      const auto& pose = c.at("world_from_camera");
      if (pose.size() != 16) fail(what, ": camera.world_from_camera needs 16 numbers");
      Eigen::Matrix4d m;
      for (int r = 0; r < 4; ++r)
        for (int col = 0; col < 4; ++col) m(r, col) = pose[size_t(r * 4 + col)].get<double>();
      s.world_from_camera.matrix() = m;
    }
    if (j.contains("levelling")) s.levelling = levelling_of(j["levelling"], what);
    if (j.contains("workspace")) {
      const auto& w = j["workspace"];
      s.workspace.method = w.at("method").get<std::string>();
      s.workspace.size_m = {w.at("width_mm").get<double>() / 1000,
                            w.at("height_mm").get<double>() / 1000};
      const auto& c = w.at("centre_mm");
      if (c.size() != 2) fail(what, ": scene.json: workspace.centre_mm needs 2 numbers");
      s.workspace.centre_xy = {c[0].get<double>() / 1000, c[1].get<double>() / 1000};
      s.workspace.support_px = json_int_or(w, "support_px", 0);
      s.workspace.views = json_int_or(w, "views", 1);
      for (const auto& l : w.value("view_levelling", json::array()))
        s.workspace.view_levelling.push_back(levelling_of(l, what));
      if (!s.workspace.size_m.allFinite() || !s.workspace.centre_xy.allFinite())
        fail(what, ": scene.json: workspace sizes and centre must be finite");
    }
  } catch (const json::exception& e) {
    fail(what, ": scene.json: ", e.what());
  }
  s.rgb = read_image(d / "rgb.png", cv::IMREAD_COLOR, what);
  s.height = read_image(d / "height.tiff", cv::IMREAD_UNCHANGED, what);
  s.valid = read_image(d / "valid.png", cv::IMREAD_GRAYSCALE, what);
  if (fs::exists(d / "objects.png"))
    s.objects = read_image(d / "objects.png", cv::IMREAD_UNCHANGED, what);
  if (s.height.type() != CV_32F) fail(what, ": height.tiff must be float32 metres");
  int width_px = -1, height_px = -1;
  try {
    width_px = json_int_or(j, "width_px", -1);
    height_px = json_int_or(j, "height_px", -1);
  } catch (const json::exception& e) {
    fail(what, ": scene.json: ", e.what());
  }
  if (s.cols() != width_px || s.rows() != height_px)
    fail(what, ": rgb.png is ", s.cols(), " x ", s.rows(), " but scene.json says ", width_px, " x ",
         height_px);
  s.validate(what);
  return s;
}

}  // namespace xg
