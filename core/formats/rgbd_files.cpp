#include "core/formats/rgbd_files.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>

#include "core/common/error.h"
#include "core/formats/format_util.h"
#include "core/io/atomic_file.h"

using nlohmann::json;

namespace xg {

namespace {

double number(const json& j, const char* key, const std::string& what) {
  if (!j.contains(key)) fail(what, ": missing \"", key, "\"");
  const json& v = j[key];
  if (!v.is_number()) fail(what, ": \"", key, "\" must be a number, got ", v.dump());
  return v.get<double>();
}

int integer(const json& j, const char* key, const std::string& what) {
  const double v = number(j, key, what);
  if (v != std::floor(v) || std::abs(v) > 1e9)
    fail(what, ": \"", key, "\" must be a whole number, got ", v);
  return int(v);
}

}  // namespace

CameraFile load_camera_json(const std::string& path) {
  const std::string what = "load_camera_json: '" + path + "'";
  formats::require_file(path, "load_camera_json");
  json j;
  try {
    j = json::parse(read_file(path, "load_camera_json"));
  } catch (const json::exception& e) {
    fail(what, ": not valid JSON: ", e.what());
  }
  if (!j.is_object()) fail(what, ": expected a JSON object");
  CameraFile c;
  c.intrinsics.fx = number(j, "fx", what);
  c.intrinsics.fy = number(j, "fy", what);
  c.intrinsics.cx = number(j, "cx", what);
  c.intrinsics.cy = number(j, "cy", what);
  c.intrinsics.width = integer(j, "width", what);
  c.intrinsics.height = integer(j, "height", what);
  c.intrinsics.validate(what);
  if (j.contains("depth_scale")) {
    c.depth_scale = number(j, "depth_scale", what);
    if (!(std::isfinite(c.depth_scale) && c.depth_scale > 0))
      fail(what, ": \"depth_scale\" must be > 0 (metres per depth unit), got ", c.depth_scale);
  }
  if (j.contains("world_from_camera") && !j["world_from_camera"].is_null()) {
    const json& p = j["world_from_camera"];
    if (!p.is_array() || p.size() != 16)
      fail(what, ": \"world_from_camera\" must be 16 numbers (row-major 4x4), got ", p.dump());
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
      for (int col = 0; col < 4; ++col) {
        const json& v = p[size_t(r * 4 + col)];
        if (!v.is_number() || !std::isfinite(v.get<double>()))
          fail(what, ": \"world_from_camera\"[", r * 4 + col, "] must be a finite number, got ",
               v.dump());
        m(r, col) = v.get<double>();
      }
    if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
      fail(what, ": \"world_from_camera\" last row must be 0 0 0 1");
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    const double err = (r * r.transpose() - Eigen::Matrix3d::Identity()).norm();
    if (err > 1e-4 || r.determinant() < 0)
      fail(what, ": \"world_from_camera\" rotation is not orthonormal (|R R^T - I| = ", err,
           ", det = ", r.determinant(), ")");
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.matrix() = m;
    c.world_from_camera = pose;
  }
  return c;
}

DepthImage load_depth_image(const std::string& path, double depth_scale) {
  const std::string what = "load_depth_image";
  if (!(std::isfinite(depth_scale) && depth_scale > 0))
    fail(what, ": depth_scale for '", path, "' must be > 0, got ", depth_scale);
  const cv::Mat raw = formats::read_image(path, cv::IMREAD_UNCHANGED | cv::IMREAD_ANYDEPTH, what);
  if (raw.channels() != 1)
    fail(what, ": '", path, "' has ", raw.channels(), " channels; depth must be single-channel");
  DepthImage out;
  out.metres = cv::Mat(raw.size(), CV_32F, cv::Scalar(0));
  const int depth = raw.depth();
  if (depth == CV_8U || depth == CV_8S)
    fail(what, ": '", path, "' is 8-bit; depth must be 16-bit (units of depth_scale) or float ",
         "metres");
  for (int v = 0; v < raw.rows; ++v)
    for (int u = 0; u < raw.cols; ++u) {
      double d = 0;
      switch (depth) {
        case CV_16U:
          d = raw.at<uint16_t>(v, u) * depth_scale;
          break;
        case CV_16S:
          d = raw.at<int16_t>(v, u) * depth_scale;
          break;
        case CV_32S:
          d = raw.at<int32_t>(v, u) * depth_scale;
          break;
        case CV_32F:
          d = raw.at<float>(v, u);
          break;
        case CV_64F:
          d = raw.at<double>(v, u);
          break;
        default:
          fail(what, ": '", path, "' has an unsupported pixel type");
      }
      if (!std::isfinite(d) || d < 0) {
        ++out.invalid;
        d = 0;
      }
      if (d == 0) ++out.missing;
      out.metres.at<float>(v, u) = float(d);
    }
  if (out.missing == out.metres.total())
    fail(what, ": '", path, "' has no valid depth (", out.invalid, " of ", out.metres.total(),
         " pixels NaN/inf/negative, the rest 0)");
  return out;
}

RgbdFrame load_rgbd(const std::string& rgb_path, const std::string& depth_path,
                    const std::string& camera_json_path) {
  const std::string what = "load_rgbd";
  const CameraFile cam = load_camera_json(camera_json_path);
  DepthImage depth = load_depth_image(depth_path, cam.depth_scale);
  const CameraIntrinsics& k = cam.intrinsics;
  if (depth.metres.cols != k.width || depth.metres.rows != k.height)
    fail(what, ": depth '", depth_path, "' is ", depth.metres.cols, " x ", depth.metres.rows,
         " but '", camera_json_path, "' says ", k.width, " x ", k.height);
  RgbdFrame frame;
  frame.intrinsics = k;
  frame.depth = depth.metres;
  if (rgb_path.empty()) {
    frame.rgb = cv::Mat(k.height, k.width, CV_8UC3, cv::Scalar(128, 128, 128));
  } else {
    frame.rgb = formats::read_image(rgb_path, cv::IMREAD_COLOR, what);
    if (frame.rgb.cols != k.width || frame.rgb.rows != k.height)
      fail(what, ": colour '", rgb_path, "' is ", frame.rgb.cols, " x ", frame.rgb.rows,
           " but depth '", depth_path, "' and '", camera_json_path, "' are ", k.width, " x ",
           k.height);
  }
  if (cam.world_from_camera) {
    frame.world_from_camera = *cam.world_from_camera;
    frame.has_pose = true;
  }
  return frame;
}

}  // namespace xg
