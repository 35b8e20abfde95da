#include "core/formats/cornell.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "core/common/error.h"
#include "core/formats/format_util.h"

namespace fs = std::filesystem;

namespace xg {

namespace {

constexpr const char* kWhat = "load_cornell";
constexpr double kMaxCameraFitRmsPx = 1.5;

std::string upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = char(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

struct PinholeFit {
  bool ok = false;
  double fx = 0, fy = 0, cx = 0, cy = 0, rms = 0;
};

// Least squares u = fx * a + cx over (a, u) pairs; returns false when degenerate.
bool fit_line(const std::vector<std::pair<double, double>>& au, double& f, double& c) {
  double saa = 0, sa = 0, sau = 0, su = 0;
  const double n = double(au.size());
  for (const auto& [a, u] : au) {
    saa += a * a;
    sa += a;
    sau += a * u;
    su += u;
  }
  const double det = n * saa - sa * sa;
  if (!(std::abs(det) > 1e-12 * std::max(1.0, n * saa))) return false;
  f = (n * sau - sa * su) / det;
  c = (su - f * sa) / n;
  return std::isfinite(f) && std::isfinite(c) && f != 0;
}

PinholeFit fit_pinhole(const PointCloud& grid, int width) {
  std::vector<std::pair<double, double>> xu, yv;
  for (size_t i = 0; i < grid.size(); ++i) {
    const Eigen::Vector3f& p = grid.points[i];
    if (!std::isfinite(p.z()) || std::abs(p.z()) < 1e-6) continue;
    const int u = int(i % size_t(width)), v = int(i / size_t(width));
    xu.emplace_back(p.x() / p.z(), u);
    yv.emplace_back(p.y() / p.z(), v);
  }
  PinholeFit fit;
  if (xu.size() < 10) return fit;
  if (!fit_line(xu, fit.fx, fit.cx) || !fit_line(yv, fit.fy, fit.cy)) return fit;
  double sq = 0;
  for (size_t k = 0; k < xu.size(); ++k) {
    const double eu = fit.fx * xu[k].first + fit.cx - xu[k].second;
    const double ev = fit.fy * yv[k].first + fit.cy - yv[k].second;
    sq += eu * eu + ev * ev;
  }
  fit.rms = std::sqrt(sq / double(xu.size()));
  fit.ok = fit.rms <= kMaxCameraFitRmsPx;
  return fit;
}

}  // namespace

PointCloud read_cornell_pcd(const std::string& path, int image_width, int image_height,
                            std::vector<int>* pixel_index) {
  if (image_width < 1 || image_height < 1)
    fail(kWhat, ": image size for '", path, "' must be positive, got ", image_width, " x ",
         image_height);
  const std::vector<std::string> lines = formats::read_lines(path, kWhat);
  std::vector<std::string> fields;
  std::vector<int> counts;
  long long points_declared = -1, width = -1, height = -1;
  size_t data_start = lines.size();
  bool have_data = false;
  auto header_int = [&](const std::vector<std::string_view>& t, size_t n) -> long long {
    if (t.size() != 2) fail(kWhat, ": '", path, "' line ", n, ": ", t[0], " needs one number");
    const auto v = formats::parse_double(t[1]);
    if (!v || *v < 0 || *v != std::floor(*v) || *v > 1e12)
      fail(kWhat, ": '", path, "' line ", n, ": ", t[0], " must be a whole number, got \"", t[1],
           "\"");
    return (long long)*v;
  };
  for (size_t i = 0; i < lines.size() && !have_data; ++i) {
    const size_t n = i + 1;
    const std::string_view line = formats::trim(lines[i]);
    if (line.empty() || line.front() == '#') continue;
    const auto t = formats::split(line, " \t", true);
    const std::string key = upper(t[0]);
    if (key == "VERSION" || key == "VIEWPOINT" || key == "SIZE" || key == "TYPE") continue;
    if (key == "FIELDS") {
      for (size_t k = 1; k < t.size(); ++k) fields.emplace_back(t[k]);
    } else if (key == "COUNT") {
      for (size_t k = 1; k < t.size(); ++k) {
        const auto c = formats::parse_double(t[k]);
        if (!c || *c < 1 || *c != std::floor(*c) || *c > 1024)
          fail(kWhat, ": '", path, "' line ", n, ": COUNT entries must be whole numbers >= 1");
        counts.push_back(int(*c));
      }
    } else if (key == "WIDTH") {
      width = header_int(t, n);
    } else if (key == "HEIGHT") {
      height = header_int(t, n);
    } else if (key == "POINTS") {
      points_declared = header_int(t, n);
    } else if (key == "DATA") {
      if (t.size() != 2 || upper(t[1]) != "ASCII")
        fail(kWhat, ": '", path, "' line ", n, ": only DATA ascii is supported, got \"", line,
             "\"");
      have_data = true;
      data_start = i + 1;
    } else {
      fail(kWhat, ": '", path, "' line ", n, ": unexpected header line \"", line,
           "\" (not a PCD ASCII file?)");
    }
  }
  if (!have_data) fail(kWhat, ": '", path, "' has no DATA line (not a PCD file?)");
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (counts.size() != fields.size())
    fail(kWhat, ": '", path, "': FIELDS names ", fields.size(), " fields but COUNT gives ",
         counts.size());
  std::map<std::string, int> column;
  int columns = 0;
  for (size_t k = 0; k < fields.size(); ++k) {
    column[fields[k]] = columns;
    columns += counts[k];
  }
  for (const char* need : {"x", "y", "z", "index"})
    if (!column.count(need))
      fail(kWhat, ": '", path, "': FIELDS lacks \"", need, "\" (expected x y z rgb index)");
  if (points_declared < 0 && width >= 0 && height >= 0) {
    // Each is at most 1e12: their product could overflow.
    if (double(width) * double(height) > 1e12)
      fail(kWhat, ": '", path, "': WIDTH x HEIGHT = ", width, " x ", height,
           " is more points than a file can hold");
    points_declared = width * height;
  }

  PointCloud cloud;
  if (pixel_index) pixel_index->clear();
  const long long max_index = (long long)image_width * image_height;
  long long data_lines = 0;
  const size_t cx = size_t(column["x"]), cy = size_t(column["y"]), cz = size_t(column["z"]),
               ci = size_t(column["index"]);
  std::vector<double> value(static_cast<size_t>(columns));
  for (size_t i = data_start; i < lines.size(); ++i) {
    const size_t n = i + 1;
    const std::string_view line = formats::trim(lines[i]);
    if (line.empty()) continue;
    ++data_lines;
    const auto t = formats::split(line, " \t", true);
    if (int(t.size()) != columns)
      fail(kWhat, ": '", path, "' line ", n, ": expected ", columns, " numbers, got ", t.size());
    for (int k = 0; k < columns; ++k) {
      const auto v = formats::parse_double(t[size_t(k)]);
      if (!v) fail(kWhat, ": '", path, "' line ", n, ": \"", t[size_t(k)], "\" is not a number");
      value[size_t(k)] = *v;
    }
    const double x = value[cx], y = value[cy], z = value[cz], idx = value[ci];
    if (!std::isfinite(idx) || idx != std::floor(idx) || idx < 0 || idx >= double(max_index))
      fail(kWhat, ": '", path, "' line ", n, ": index ", idx, " is outside [0, ", max_index,
           ") for a ", image_width, " x ", image_height, " image");
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) continue;
    cloud.points.emplace_back(float(x / 1000), float(y / 1000), float(z / 1000));
    if (pixel_index) pixel_index->push_back(int(idx));
  }
  if (points_declared >= 0 && data_lines != points_declared)
    fail(kWhat, ": '", path, "' declares ", points_declared, " points but has ", data_lines,
         " data lines", data_lines < points_declared ? " (truncated?)" : "");
  if (cloud.empty())
    fail(kWhat, ": '", path, "' has no finite point (", data_lines, " data lines)");
  cloud.width = int(cloud.size());
  cloud.height = 1;
  return cloud;
}

std::vector<std::array<Eigen::Vector2d, 4>> read_cornell_rectangles(const std::string& path,
                                                                    int* skipped) {
  const std::vector<std::string> lines = formats::read_lines(path, kWhat);
  std::vector<Eigen::Vector2d> pts;
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string_view line = formats::trim(lines[i]);
    if (line.empty()) continue;
    const auto t = formats::split(line, " \t,", true);
    if (t.size() != 2)
      fail(kWhat, ": '", path, "' line ", i + 1, ": expected 2 numbers \"x y\", got ", t.size(),
           " fields in \"", line, "\"");
    const auto x = formats::parse_double(t[0]), y = formats::parse_double(t[1]);
    if (!x || !y)
      fail(kWhat, ": '", path, "' line ", i + 1, ": expected 2 numbers \"x y\", got \"", line,
           "\"");
    pts.emplace_back(*x, *y);
  }
  if (pts.size() % 4 != 0)
    fail(kWhat, ": '", path, "' has ", pts.size(),
         " corner lines, not a multiple of 4 (4 lines per rectangle)");
  std::vector<std::array<Eigen::Vector2d, 4>> out;
  int nan = 0;
  for (size_t r = 0; r < pts.size(); r += 4) {
    std::array<Eigen::Vector2d, 4> rect{pts[r], pts[r + 1], pts[r + 2], pts[r + 3]};
    bool finite = true;
    for (const auto& p : rect) finite = finite && p.allFinite();
    if (finite)
      out.push_back(rect);
    else
      ++nan;
  }
  if (skipped) *skipped = nan;
  return out;
}

CornellScene load_cornell(const std::string& pcd_path, const CornellOptions& options) {
  options.scene.validate(kWhat);
  const fs::path p(pcd_path);
  if (p.extension() != ".txt") fail(kWhat, ": '", pcd_path, "' should be a pcdNNNN.txt file");
  const std::string stem = (p.parent_path() / p.stem()).string();
  const std::string png_path = stem + "r.png";
  const std::string cpos_path = stem + "cpos.txt";
  const std::string cneg_path = stem + "cneg.txt";

  formats::require_file(pcd_path, kWhat);
  const cv::Mat bgr = formats::read_image(png_path, cv::IMREAD_COLOR, kWhat);
  const int W = bgr.cols, H = bgr.rows;
  std::vector<int> index;
  const PointCloud raw = read_cornell_pcd(pcd_path, W, H, &index);
  int skipped_pos = 0, skipped_neg = 0;
  const auto pos_rects = read_cornell_rectangles(cpos_path, &skipped_pos);
  std::vector<std::array<Eigen::Vector2d, 4>> neg_rects;
  std::error_code ec;
  if (options.load_negatives && fs::exists(cneg_path, ec))
    neg_rects = read_cornell_rectangles(cneg_path, &skipped_neg);

  // Organised camera cloud on the image grid, coloured from the PNG.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  PointCloud grid;
  grid.width = W;
  grid.height = H;
  grid.points.assign(size_t(W) * H, Eigen::Vector3f(nan, nan, nan));
  grid.colors.resize(grid.points.size());
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) grid.colors[size_t(v) * W + u] = bgr.at<cv::Vec3b>(v, u);
  for (size_t k = 0; k < raw.size(); ++k) grid.points[size_t(index[k])] = raw.points[k];

  // A proper camera frame (z forward, then x right and y down) from the fitted pinhole.
  std::vector<float> zs;
  for (const auto& q : raw.points) zs.push_back(q.z());
  std::nth_element(zs.begin(), zs.begin() + long(zs.size() / 2), zs.end());
  if (zs[zs.size() / 2] < 0)
    for (auto& q : grid.points) q.z() = -q.z();
  PinholeFit fit = fit_pinhole(grid, W);
  CornellScene out;
  out.camera_fit_rms_px = fit.rms;
  if (fit.ok) {
    const bool flip_x = fit.fx < 0, flip_y = fit.fy < 0;
    for (auto& q : grid.points) {
      if (flip_x) q.x() = -q.x();
      if (flip_y) q.y() = -q.y();
    }
    out.fitted_camera = CameraIntrinsics{std::abs(fit.fx), std::abs(fit.fy), fit.cx, fit.cy, W, H};
  }

  // No pose: the world frame is the fitted support plane.
  CameraCloudInfo info;
  info.camera = out.fitted_camera;
  FrameScene made = scene_from_camera(grid, options.scene, info);
  const WorldCloud& world = made.world;
  out.plane = *world.plane;
  const SceneFromCloudOptions& so = options.scene;
  out.scene = std::move(made.scene);
  out.scene.source = "cornell";
  out.scene.name = p.stem().string();

  auto world_point = [&](int u, int v) -> const Eigen::Vector3f* {
    if (u < 0 || v < 0 || u >= W || v >= H) return nullptr;
    const Eigen::Vector3f& q = world.cloud.points[size_t(v) * W + u];
    return q.allFinite() ? &q : nullptr;
  };
  // Median surface height around an image point (0 when no point lies near).
  auto surface_height = [&](const Eigen::Vector2d& c) {
    for (int r : {3, 6, 12, 24}) {
      std::vector<float> z;
      for (int v = int(std::lround(c.y())) - r; v <= int(std::lround(c.y())) + r; ++v)
        for (int u = int(std::lround(c.x())) - r; u <= int(std::lround(c.x())) + r; ++u)
          if (const auto* q = world_point(u, v)) z.push_back(q->z());
      if (!z.empty()) {
        std::nth_element(z.begin(), z.begin() + long(z.size() / 2), z.end());
        return double(z[z.size() / 2]);
      }
    }
    return 0.0;
  };
  auto map_rect = [&](const std::array<Eigen::Vector2d, 4>& rect,
                      std::vector<DatasetGrasp>& dest) -> bool {
    std::array<Eigen::Vector2d, 4> corners;
    const Eigen::Vector2d centre = (rect[0] + rect[1] + rect[2] + rect[3]) / 4;
    if (!(centre.x() >= 0 && centre.x() < W && centre.y() >= 0 && centre.y() < H)) return false;
    const double h = surface_height(centre);
    for (int c = 0; c < 4; ++c) {
      bool placed = false;
      if (out.fitted_camera)
        if (const auto w = deproject_onto_plane(*out.fitted_camera, world.world_from_camera,
                                                rect[c].x(), rect[c].y(), h)) {
          corners[c] = so.world_to_pixel(w->x(), w->y());
          placed = true;
        }
      for (int r = 0; r <= 20 && !placed; ++r) {  // nearest valid pixel (fallback)
        const int u0 = int(std::lround(rect[c].x())), v0 = int(std::lround(rect[c].y()));
        for (int dv = -r; dv <= r && !placed; ++dv)
          for (int du = -r; du <= r && !placed; ++du) {
            if (std::max(std::abs(du), std::abs(dv)) != r) continue;
            if (const auto* q = world_point(u0 + du, v0 + dv)) {
              corners[c] = so.world_to_pixel(q->x(), q->y());
              placed = true;
            }
          }
      }
      if (!placed) return false;
    }
    dest.push_back(grasp_from_corners(corners, so.m_per_px));
    return true;
  };
  out.skipped_rectangles = skipped_pos + skipped_neg;
  for (const auto& r : pos_rects)
    if (!map_rect(r, out.positives)) ++out.skipped_rectangles;
  for (const auto& r : neg_rects)
    if (!map_rect(r, out.negatives)) ++out.skipped_rectangles;
  if (out.positives.empty())
    fail(kWhat, ": '", cpos_path, "' has no usable rectangle (", pos_rects.size() + skipped_pos,
         " given; NaN or outside the image are skipped)");
  out.scene.validate(std::string(kWhat) + " '" + pcd_path + "'");
  return out;
}

}  // namespace xg
