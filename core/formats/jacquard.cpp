#include "core/formats/jacquard.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/common/error.h"
#include "core/formats/format_util.h"

namespace fs = std::filesystem;

namespace xg {

namespace {

constexpr const char* kWhat = "load_jacquard";
constexpr const char* kGraspsSuffix = "_grasps.txt";

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void validate(const JacquardOptions& o) {
  if (o.size < 1 || o.size > 16384) fail(kWhat, ": scene size must be in [1, 16384], got ", o.size);
  SceneGrid::validate_resolution(o.m_per_px, kWhat);
  if (!(std::isfinite(o.workspace_m) && o.workspace_m >= 0))
    fail(kWhat, ": workspace_m must be >= 0 (0 = size x m_per_px), got ", o.workspace_m);
  if (!(o.table_percentile > 0 && o.table_percentile <= 1))
    fail(kWhat, ": table_percentile must be in (0, 1], got ", o.table_percentile);
}

}  // namespace

std::vector<std::string> list_jacquard_scenes(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) fail("list_jacquard_scenes: '", dir, "' is not a folder");
  std::vector<std::string> out;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && ends_with(name, kGraspsSuffix))
      out.push_back((entry.path().parent_path() /
                     name.substr(0, name.size() - std::string(kGraspsSuffix).size()))
                        .string());
  }
  if (ec) fail("list_jacquard_scenes: cannot list '", dir, "': ", ec.message());
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<JacquardGraspLine> read_jacquard_grasps(const std::string& path) {
  const std::vector<std::string> lines = formats::read_lines(path, kWhat);
  std::vector<JacquardGraspLine> out;
  for (size_t i = 0; i < lines.size(); ++i) {
    const int n = int(i + 1);
    const std::string_view line = formats::trim(lines[i]);
    if (line.empty()) continue;
    const auto fields = formats::split(line, ";", false);
    if (fields.size() != 5)
      fail(kWhat, ": '", path, "' line ", n,
           ": expected 5 ';'-separated numbers x;y;theta;w;h, got ", fields.size(), " fields in \"",
           line, "\"");
    double v[5];
    for (int k = 0; k < 5; ++k) {
      const auto d = formats::parse_double(fields[size_t(k)]);
      if (!d || !std::isfinite(*d))
        fail(kWhat, ": '", path, "' line ", n, ": field ", k + 1, " (\"",
             formats::trim(fields[size_t(k)]), "\") is not a finite number");
      v[k] = *d;
    }
    if (!(v[3] > 0) || !(v[4] > 0))
      fail(kWhat, ": '", path, "' line ", n, ": opening w and jaw size h must be > 0, got w=", v[3],
           " h=", v[4]);
    out.push_back({v[0], v[1], v[2], v[3], v[4], n});
  }
  if (out.empty()) fail(kWhat, ": '", path, "' has no grasp lines");
  return out;
}

JacquardScene load_jacquard(const std::string& arg, const JacquardOptions& o) {
  validate(o);
  std::string prefix = arg;
  std::error_code ec;
  if (fs::is_directory(arg, ec)) {
    const auto scenes = list_jacquard_scenes(arg);
    if (scenes.empty()) fail(kWhat, ": folder '", arg, "' has no *", kGraspsSuffix);
    if (scenes.size() > 1)
      fail(kWhat, ": folder '", arg, "' holds ", scenes.size(),
           " scenes; pass one prefix such as '", scenes.front(), "'");
    prefix = scenes.front();
  }
  const std::string rgb_path = prefix + "_RGB.png";
  const std::string depth_path =
      prefix + (o.depth == JacquardDepth::kPerfect ? "_perfect_depth.tiff" : "_stereo_depth.tiff");
  const std::string mask_path = prefix + "_mask.png";
  const std::string grasps_path = prefix + kGraspsSuffix;

  const cv::Mat rgb = formats::read_image(rgb_path, cv::IMREAD_COLOR, kWhat);
  const cv::Mat depth = formats::read_image(depth_path, cv::IMREAD_UNCHANGED, kWhat);
  const cv::Mat mask = formats::read_image(mask_path, cv::IMREAD_GRAYSCALE, kWhat);
  const std::vector<JacquardGraspLine> lines = read_jacquard_grasps(grasps_path);
  if (depth.type() != CV_32FC1)
    fail(kWhat, ": '", depth_path, "' must be single-channel float32 depth in metres, got ",
         depth.channels(), " channel(s) of depth code ", depth.depth());
  if (depth.size() != rgb.size())
    fail(kWhat, ": '", depth_path, "' is ", depth.cols, " x ", depth.rows, " but '", rgb_path,
         "' is ", rgb.cols, " x ", rgb.rows);
  if (mask.size() != rgb.size())
    fail(kWhat, ": '", mask_path, "' is ", mask.cols, " x ", mask.rows, " but '", rgb_path, "' is ",
         rgb.cols, " x ", rgb.rows);

  JacquardScene out;
  // Valid depth, and the table depth from the background.
  const int W = rgb.cols, H = rgb.rows;
  for (const JacquardGraspLine& l : lines)
    if (!(l.x >= 0 && l.x < W && l.y >= 0 && l.y < H))
      fail(kWhat, ": '", grasps_path, "' line ", l.line, ": grasp centre (", l.x, ", ", l.y,
           ") is outside the ", W, " x ", H, " image");
  cv::Mat valid(H, W, CV_32F, cv::Scalar(0));
  double mask_max = 0;
  cv::minMaxLoc(mask, nullptr, &mask_max);
  const double mask_cut = mask_max / 2;
  std::vector<float> background;
  size_t valid_count = 0;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const float d = depth.at<float>(v, u);
      if (!std::isfinite(d) || d < 0) ++out.invalid_depth_pixels;
      if (!(std::isfinite(d) && d > 0)) continue;
      valid.at<float>(v, u) = 1;
      ++valid_count;
      if (!(mask.at<uint8_t>(v, u) > mask_cut)) background.push_back(d);
    }
  if (valid_count == 0)
    fail(kWhat, ": '", depth_path, "' has no valid depth (", out.invalid_depth_pixels, " of ",
         depth.total(), " pixels NaN/inf/negative, the rest 0)");
  if (background.empty())
    fail(kWhat, ": '", mask_path,
         "' leaves no background pixel with valid depth to find the table");
  const size_t k = size_t(std::floor(o.table_percentile * double(background.size() - 1)));
  std::nth_element(background.begin(), background.begin() + long(k), background.end());
  out.table_depth_m = background[k];

  cv::Mat height_v(H, W, CV_32F, cv::Scalar(0));  // height x valid
  cv::Mat object(H, W, CV_32F, cv::Scalar(0));
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      if (valid.at<float>(v, u) > 0)
        height_v.at<float>(v, u) = std::max(0.0f, float(out.table_depth_m) - depth.at<float>(v, u));
      object.at<float>(v, u) = mask.at<uint8_t>(v, u) > mask_cut ? 1.0f : 0.0f;
    }

  // Resample to whole scene pixels and centre in the scene.
  const double workspace = o.workspace_m > 0 ? o.workspace_m : o.size * o.m_per_px;
  const int nw = std::max(1, int(std::lround(workspace / o.m_per_px)));
  const int nh = std::max(1, int(std::lround(double(nw) * H / W)));
  const double sx = double(nw) / W, sy = double(nh) / H;  // scene px per source px
  out.source_m_per_px = o.m_per_px * sx;
  const int interp = nw < W ? cv::INTER_AREA : cv::INTER_LINEAR;
  cv::Mat rgb_r, hv_r, valid_r, object_r;
  cv::resize(rgb, rgb_r, cv::Size(nw, nh), 0, 0, interp);
  cv::resize(height_v, hv_r, cv::Size(nw, nh), 0, 0, interp);
  cv::resize(valid, valid_r, cv::Size(nw, nh), 0, 0, interp);
  cv::resize(object, object_r, cv::Size(nw, nh), 0, 0, interp);
  const int off_u = int(std::floor((o.size - nw) / 2.0));
  const int off_v = int(std::floor((o.size - nh) / 2.0));

  Scene& s = out.scene;
  s.m_per_px = o.m_per_px;
  s.source = "jacquard";
  s.name = fs::path(prefix).filename().string();
  s.rgb = cv::Mat(o.size, o.size, CV_8UC3, cv::Scalar(0, 0, 0));
  s.height = cv::Mat(o.size, o.size, CV_32F, cv::Scalar(0));
  s.valid = cv::Mat(o.size, o.size, CV_8U, cv::Scalar(0));
  s.objects = cv::Mat(o.size, o.size, CV_16U, cv::Scalar(0));
  for (int v = 0; v < o.size; ++v)
    for (int u = 0; u < o.size; ++u) {
      const int ru = u - off_u, rv = v - off_v;
      if (ru < 0 || rv < 0 || ru >= nw || rv >= nh) continue;
      s.rgb.at<cv::Vec3b>(v, u) = rgb_r.at<cv::Vec3b>(rv, ru);
      const float frac = valid_r.at<float>(rv, ru);
      if (frac >= 0.5f) {
        s.valid.at<uint8_t>(v, u) = 255;
        s.height.at<float>(v, u) = std::max(0.0f, hv_r.at<float>(rv, ru) / frac);
      }
      if (object_r.at<float>(rv, ru) >= 0.5f) s.objects.at<uint16_t>(v, u) = 1;
    }
  if (cv::countNonZero(s.objects) == 0)
    fail(kWhat, ": '", mask_path, "' marks no object pixel",
         mask_max > 0 ? " at the scene's resolution (the object is too small)" : "");
  const std::string id =
      s.name.find('_') == std::string::npos ? s.name : s.name.substr(s.name.find('_') + 1);
  s.object_info.push_back({1, "jacquard:" + id, false, 0});

  for (const JacquardGraspLine& l : lines) {
    DatasetGrasp g;
    g.centre_px = {(l.x + 0.5) * sx - 0.5 + off_u, (l.y + 0.5) * sy - 0.5 + off_v};
    g.angle_rad = normalize_half_turn(-l.theta_deg * M_PI / 180);
    g.opening_m = l.w * out.source_m_per_px;
    g.jaw_m = l.h * out.source_m_per_px;
    g.corners_px = grasp_corners(g.centre_px, g.angle_rad, l.w * sx, l.h * sx);
    out.grasps.push_back(g);
  }
  s.validate(std::string(kWhat) + " '" + prefix + "'");
  return out;
}

}  // namespace xg
