#include "core/scene/from_camera.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <tuple>
#include <unordered_set>

#include "core/cloud/segment.h"
#include "core/common/error.h"

namespace xg {

namespace {

bool finite3(const Eigen::Vector3f& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

// World frame of the scene: the input world frame moved so that centre_xy is the origin.
Eigen::Isometry3d scene_from_world(const SceneFromCloudOptions& o) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(-o.centre_xy.x(), -o.centre_xy.y(), 0);
  return t;
}

}  // namespace

std::optional<Eigen::Vector3d> deproject_onto_plane(const CameraIntrinsics& k,
                                                    const Eigen::Isometry3d& world_from_camera,
                                                    double u, double v, double h) {
  const Eigen::Vector3d ray = deproject(k, u, v, 1.0);  // camera frame, depth 1
  const Eigen::Matrix3d r = world_from_camera.linear();
  const Eigen::Vector3d t = world_from_camera.translation();
  const double denom = r.row(2).dot(ray);
  if (!(std::abs(denom) > 1e-9)) return std::nullopt;
  const double s = (h - t.z()) / denom;
  if (!(s > 0)) return std::nullopt;
  return Eigen::Vector3d(r * (s * ray) + t);
}

void SceneFromCloudOptions::validate(const std::string& what) const {
  SceneGrid::validate(what);
  if (fill_min_neighbours < 1 || fill_min_neighbours > 8)
    fail(what, ": fill_min_neighbours must be in [1, 8], got ", fill_min_neighbours);
  if (surface_fill_max_px < 1 || surface_fill_max_px > 64)
    fail(what, ": surface_fill_max_px must be in [1, 64], got ", surface_fill_max_px);
  if (!(std::isfinite(surface_fill_step_m) && surface_fill_step_m >= 0 && surface_fill_step_m <= 1))
    fail(what, ": surface_fill_step must be in [0, 1000] mm, got ", surface_fill_step_m * 1000,
         " mm");
  if (refine_pose_with_plane) pose_refine.validate(what);
  workspace.validate(what);
}

void WorkspaceOptions::validate(const std::string& what) const {
  if (max_px < kMinWorkspacePx || max_px > 16384)
    fail(what, ": workspace.max_px must be in [", kMinWorkspacePx, ", 16384], got ", max_px);
  if (mode == WorkspaceMode::kSize && !(size_m.allFinite() && size_m.x() > 0 && size_m.y() > 0))
    fail(what, ": workspace size must be positive and finite, got ", size_m.x() * 1000, " x ",
         size_m.y() * 1000, " mm");
  if (!(std::isfinite(support_band_m) && support_band_m > 0 && support_band_m <= 1))
    fail(what, ": workspace.support_band must be in (0, 1000] mm, got ", support_band_m * 1000,
         " mm");
  if (!(std::isfinite(min_line_fraction) && min_line_fraction >= 0 && min_line_fraction <= 1))
    fail(what, ": workspace.min_line_fraction must be in [0, 1], got ", min_line_fraction);
  if (!(std::isfinite(margin_m) && margin_m >= 0 && margin_m <= 10))
    fail(what, ": workspace.margin must be in [0, 10000] mm, got ", margin_m * 1000, " mm");
  if (min_support_px < 1)
    fail(what, ": workspace.min_support_px must be >= 1, got ", min_support_px);
}

namespace {

const char* workspace_method(WorkspaceMode mode) {
  switch (mode) {
    case WorkspaceMode::kSize:
      return "size";
    case WorkspaceMode::kAuto:
      return "auto";
    default:
      return "grid";
  }
}

// A workspace of cols x rows pixels is refused outside [kMinWorkspacePx, max_px] a side.
void check_workspace_px(int cols, int rows, const SceneFromCloudOptions& o, const char* region,
                        const std::string& what) {
  const int lo = std::min(cols, rows), hi = std::max(cols, rows);
  if (lo >= kMinWorkspacePx && hi <= o.workspace.max_px) return;
  char size[160];
  std::snprintf(size, sizeof size, "%.0f x %.0f mm (%d x %d px at %.2f mm/px)",
                cols * o.m_per_px * 1000, rows * o.m_per_px * 1000, cols, rows, o.m_per_px * 1000);
  if (hi > o.workspace.max_px)
    fail(what, ": workspace ", workspace_method(o.workspace.mode), ": ", region, " is ", size,
         ", beyond the ", o.workspace.max_px, " px a side a scene may have");
  fail(what, ": workspace ", workspace_method(o.workspace.mode), ": ", region, " is ", size,
       ", smaller than the ", kMinWorkspacePx, " px a side a scene needs");
}

// The extent [lo, hi) in metres of the grid lines (columns or rows; `lines` holds the line index
// of every marked pixel) that hold at least min_fraction of the median count of the lines that
// hold any: stray points make a few-pixel line and do not count, a vertical face along the edge
// (a bin's wall) only adds to a line already in, and empty lines inside (aliasing between the
// camera's pixels and the grid) do not cut the region.
std::pair<double, double> support_extent(const std::vector<int64_t>& lines, double min_fraction,
                                         double m) {
  std::map<int64_t, int> count;
  for (int64_t l : lines) ++count[l];
  std::vector<int> counts;
  counts.reserve(count.size());
  for (const auto& [line, n] : count) counts.push_back(n);
  std::nth_element(counts.begin(), counts.begin() + ptrdiff_t(counts.size() / 2), counts.end());
  const double need = std::max(1.0, min_fraction * counts[counts.size() / 2]);
  int64_t lo = 0, hi = -1;
  for (const auto& [line, n] : count)
    if (n >= need) {
      if (hi < lo) lo = line;
      hi = line;
    }
  return {double(lo) * m, double(hi + 1) * m};
}

}  // namespace

WorkspaceGrid workspace_grid(const std::vector<const PointCloud*>& clouds,
                             const SceneFromCloudOptions& o, const std::string& what) {
  o.validate(what);
  const WorkspaceOptions& w = o.workspace;
  WorkspaceGrid out;
  out.grid = o.grid();
  out.record.method = workspace_method(w.mode);
  if (w.mode == WorkspaceMode::kSize) {
    out.grid.cols = int(std::lround(w.size_m.x() / o.m_per_px));
    out.grid.rows = int(std::lround(w.size_m.y() / o.m_per_px));
    check_workspace_px(out.grid.cols, out.grid.rows, o, "the size asked", what);
  } else if (w.mode == WorkspaceMode::kAuto) {
    // The support points, marked on the scene pixels (of a grid anchored at the world origin).
    std::unordered_set<int64_t> marked;
    const double m = o.m_per_px;
    for (const PointCloud* c : clouds)
      for (const Eigen::Vector3f& p : c->points)
        if (finite3(p) && std::abs(p.z()) <= w.support_band_m && std::abs(p.x()) < 1e4 &&
            std::abs(p.y()) < 1e4) {
          const int64_t ix = int64_t(std::floor(p.x() / m)), iy = int64_t(std::floor(p.y() / m));
          marked.insert(ix * (int64_t(1) << 32) + (iy + (int64_t(1) << 31)));
        }
    if (int64_t(marked.size()) < w.min_support_px)
      fail(what, ": workspace auto: no support region: ", marked.size(),
           " scene pixels hold points within ", w.support_band_m * 1000,
           " mm of the floor (z = 0), need ", w.min_support_px);
    std::vector<int64_t> xs, ys;
    xs.reserve(marked.size());
    ys.reserve(marked.size());
    for (int64_t key : marked) {
      xs.push_back(key >> 32);
      ys.push_back((key & 0xffffffffLL) - (int64_t(1) << 31));
    }
    auto [x0, x1] = support_extent(xs, w.min_line_fraction, m);
    auto [y0, y1] = support_extent(ys, w.min_line_fraction, m);
    out.record.support_px = int(marked.size());
    // Within that extent, the largest connected support region (the marked pixels closed by one
    // pixel, so the gaps of the camera's pixel spacing do not split it): a wall's outer foot or
    // the table seen past a wall lies apart from the floor inside it.
    const int64_t ix0 = std::llround(x0 / m), iy0 = std::llround(y0 / m);
    const int64_t nx = std::llround(x1 / m) - ix0, ny = std::llround(y1 / m) - iy0;
    if (nx > 0 && ny > 0 && nx <= 16384 && ny <= 16384) {
      cv::Mat region(int(ny), int(nx), CV_8U, cv::Scalar(0));
      for (size_t k = 0; k < xs.size(); ++k)
        if (xs[k] >= ix0 && xs[k] < ix0 + nx && ys[k] >= iy0 && ys[k] < iy0 + ny)
          region.at<uint8_t>(int(ys[k] - iy0), int(xs[k] - ix0)) = 255;
      cv::Mat closed, labels, stats, centroids;
      cv::morphologyEx(region, closed, cv::MORPH_CLOSE, cv::Mat::ones(3, 3, CV_8U));
      const int n = cv::connectedComponentsWithStats(closed, labels, stats, centroids, 8, CV_32S);
      int best = 0;
      for (int l = 1; l < n; ++l)
        if (best == 0 || stats.at<int>(l, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA))
          best = l;
      std::vector<int64_t> cx, cy;
      for (int v = 0; v < region.rows; ++v)
        for (int u = 0; u < region.cols; ++u)
          if (region.at<uint8_t>(v, u) && labels.at<int>(v, u) == best) {
            cx.push_back(ix0 + u);
            cy.push_back(iy0 + v);
          }
      if (int64_t(cx.size()) >= w.min_support_px) {
        std::tie(x0, x1) = support_extent(cx, w.min_line_fraction, m);
        std::tie(y0, y1) = support_extent(cy, w.min_line_fraction, m);
        out.record.support_px = int(cx.size());
      }
    }
    out.grid.centre_xy = {(x0 + x1) / 2, (y0 + y1) / 2};
    out.grid.cols = int(std::lround((x1 - x0 + 2 * w.margin_m) / m));
    out.grid.rows = int(std::lround((y1 - y0 + 2 * w.margin_m) / m));
    check_workspace_px(out.grid.cols, out.grid.rows, o, "the support region", what);
  }
  out.record.centre_xy = out.grid.centre_xy;
  out.record.size_m = {out.grid.cols * o.m_per_px, out.grid.rows * o.m_per_px};
  return out;
}

void PoseRefineOptions::validate(const std::string& what) const {
  auto in = [&](double x, double lo, double hi) { return std::isfinite(x) && x > lo && x <= hi; };
  if (!in(search_band_m, 0, 10))
    fail(what, ": pose_refine.search_band must be in (0, 10000] mm, got ", search_band_m * 1000,
         " mm");
  if (!in(max_normal_angle_rad, 0, M_PI / 2 - 1e-6))
    fail(what, ": pose_refine.max_normal_angle must be in (0, 90) degrees, got ",
         max_normal_angle_rad * 180 / M_PI);
  if (!in(min_inlier_fraction, -1e-12, 1))
    fail(what, ": pose_refine.min_inlier_fraction must be in [0, 1], got ", min_inlier_fraction);
  if (!in(below_margin_m, 0, 10) || !in(min_below_fraction, 0, 1e6))
    fail(what,
         ": pose_refine.below_margin must be in (0, 10000] mm and min_below_fraction > 0, got ",
         below_margin_m * 1000, " mm and ", min_below_fraction);
  if (!in(tolerance_m, -1e-12, 10))
    fail(what, ": pose_refine.tolerance must be in [0, 10000] mm, got ", tolerance_m * 1000, " mm");
  if (max_points < 100) fail(what, ": pose_refine.max_points must be >= 100, got ", max_points);
  if (!in(max_shift_m, 0, 100) || !in(max_tilt_rad, 0, M_PI / 2))
    fail(what, ": pose_refine.max_shift must be > 0 and max_tilt in (0, 90] degrees, got ",
         max_shift_m * 1000, " mm and ", max_tilt_rad * 180 / M_PI, " degrees");
}

namespace {

std::string mm_deg(double z_m, double tilt_rad) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%+.1f mm at the canvas centre, tilted %.1f deg", z_m * 1000,
                tilt_rad * 180 / M_PI);
  return buf;
}

// Height of plane n·p + d = 0 (n.z > 0) over world (x, y).
double plane_z(const Plane& p, double x, double y) {
  return -(p.normal.x() * x + p.normal.y() * y + p.d) / p.normal.z();
}

}  // namespace

FloorLevelling level_on_floor(const PointCloud& cloud, const SceneFromCloudOptions& o) {
  const std::string what = "level_on_floor";
  o.validate(what);
  const PoseRefineOptions& r = o.pose_refine;
  r.validate(what);  // also when refine_pose_with_plane is off (a direct call)
  FloorLevelling out;
  out.levelling.method = "pose";
  // The searched points: over the canvas, within the band about z = 0.
  const double hx = o.cols * o.m_per_px / 2, hy = o.rows * o.m_per_px / 2;
  const double cx = o.centre_xy.x(), cy = o.centre_xy.y();
  PointCloud near;
  near.points.reserve(cloud.size() / 2);
  for (const Eigen::Vector3f& p : cloud.points)
    if (finite3(p) && std::abs(p.x() - cx) <= hx && std::abs(p.y() - cy) <= hy &&
        std::abs(p.z()) <= r.search_band_m)
      near.points.push_back(p);
  if (near.size() > r.max_points) {  // a regular subsample: the fit and its counts on fewer points
    const size_t stride = (near.size() + r.max_points - 1) / r.max_points;
    size_t k = 0;
    for (size_t i = 0; i < near.size(); i += stride) near.points[k++] = near.points[i];
    near.points.resize(k);
  }
  near.width = uint32_t(near.points.size());
  near.height = 1;
  PlaneFitOptions fit = o.plane;
  fit.axis = Eigen::Vector3d::UnitZ();
  fit.max_axis_angle_rad = r.max_normal_angle_rad;
  fit.min_inlier_fraction = 0;  // checked below, with a message of our own
  const size_t need =
      std::max(fit.min_inliers, size_t(std::ceil(r.min_inlier_fraction * double(near.size()))));
  const std::string band = " within " + std::to_string(int(std::lround(r.search_band_m * 1000))) +
                           " mm of the pose's z = 0 over the canvas";
  if (near.size() < need || near.size() < 3) {
    out.levelling.warning = "no floor: " + std::to_string(near.size()) + " points" + band +
                            " (need " + std::to_string(need) + "); the pose is kept as given";
    return out;
  }
  Plane floor;
  try {
    floor = fit_support_plane(near, fit);
  } catch (const Error& e) {
    out.levelling.warning =
        std::string("no floor") + band + " (" + e.what() + "); the pose is kept as given";
    return out;
  }
  // The floor supports everything: a plane with many points well below it is an object's top.
  for (int round = 0; round < 3; ++round) {
    PointCloud below;
    for (const Eigen::Vector3f& p : near.points)
      if (floor.distance(p.cast<double>()) < -r.below_margin_m) below.points.push_back(p);
    below.width = uint32_t(below.points.size());
    below.height = 1;
    if (double(below.size()) <
        std::max(double(fit.min_inliers), r.min_below_fraction * double(floor.inliers)))
      break;
    try {
      const Plane lower = fit_support_plane(below, fit);
      if (std::acos(std::clamp(lower.normal.z(), -1.0, 1.0)) > r.max_tilt_rad ||
          double(lower.inliers) < r.min_below_fraction * double(floor.inliers))
        break;
      floor = lower;
    } catch (const Error&) {
      break;
    }
  }
  const double tilt = std::acos(std::clamp(floor.normal.z(), -1.0, 1.0));
  const double z0 = tilt < M_PI / 2 - 1e-6 ? plane_z(floor, cx, cy) : 0;
  if (floor.inliers < need) {
    out.levelling.warning = "no floor: the best level plane (" + mm_deg(z0, tilt) + ") holds " +
                            std::to_string(floor.inliers) + " of " + std::to_string(near.size()) +
                            " points" + band + " (need " + std::to_string(need) +
                            "); the pose is kept as given";
    return out;
  }
  if (tilt > r.max_tilt_rad || std::abs(z0) > r.max_shift_m) {
    char lim[64];
    std::snprintf(lim, sizeof lim, "%.0f mm or %.0f deg", r.max_shift_m * 1000,
                  r.max_tilt_rad * 180 / M_PI);
    out.levelling.warning = "the plane found (" + mm_deg(z0, tilt) + ") is further than " + lim +
                            " from the pose's z = 0, so it is not taken for the floor; the pose "
                            "is kept as given";
    return out;
  }
  out.floor = floor;
  out.levelling.floor_found = true;
  out.levelling.floor_offset_m = z0;
  out.levelling.floor_tilt_rad = tilt;
  double worst = 0;
  for (int sx = -1; sx <= 1; sx += 2)
    for (int sy = -1; sy <= 1; sy += 2)
      worst = std::max(worst, std::abs(plane_z(floor, cx + sx * hx, cy + sy * hy)));
  if (worst <= r.tolerance_m) return out;  // the pose agrees with the floor
  // Tilt about the floor point over the canvas centre, then put that point at z = 0.
  const Eigen::Vector3d p0(cx, cy, z0);
  const Eigen::Matrix3d rot =
      Eigen::Quaterniond::FromTwoVectors(floor.normal, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  out.correction.linear() = rot;
  out.correction.translation() = Eigen::Vector3d(cx, cy, 0) - rot * p0;
  out.levelling.method = "pose+plane";
  return out;
}

WorldCloud world_cloud_from_camera_cloud(const PointCloud& camera_cloud,
                                         const std::optional<Eigen::Isometry3d>& world_from_camera,
                                         const SceneFromCloudOptions& options) {
  camera_cloud.validate("world_cloud_from_camera_cloud");
  WorldCloud out;
  if (world_from_camera) {
    out.world_from_camera = *world_from_camera;
    out.cloud = transform_cloud(camera_cloud, out.world_from_camera);
    out.levelling.method = "pose";
    if (options.refine_pose_with_plane) {
      const FloorLevelling f = level_on_floor(out.cloud, options);
      out.levelling = f.levelling;
      if (f.levelling.method == "pose+plane") {
        out.world_from_camera = f.correction * out.world_from_camera;
        out.cloud = transform_cloud(camera_cloud, out.world_from_camera);
      }
    }
    return out;
  }
  out.plane = fit_support_plane(camera_cloud, options.plane);
  out.world_from_camera = world_from_plane(*out.plane);
  out.cloud = transform_cloud(camera_cloud, out.world_from_camera);
  out.levelling.method = "plane";
  out.levelling.floor_found = true;
  return out;
}

WorldCloud world_cloud_from_rgbd(const RgbdFrame& frame, const SceneFromCloudOptions& options) {
  std::optional<Eigen::Isometry3d> pose;
  if (frame.has_pose) pose = frame.world_from_camera;
  return world_cloud_from_camera_cloud(cloud_from_rgbd(frame), pose, options);
}

namespace {

// The pixels of `index` no point fell in (-1), under a small smooth triangle of neighbouring
// camera pixels of the organised `cloud`: the triangle's corner nearest to the pixel, the highest
// such corner where several triangles cover it (SceneFromCloudOptions::fill_surfaces).
void fill_from_surfaces(const PointCloud& cloud, const SceneFromCloudOptions& o, cv::Mat& index) {
  const int w = cloud.width, h = cloud.height;
  std::vector<Eigen::Vector2d> uv(cloud.size());
  std::vector<char> finite(cloud.size(), 0);
  for (size_t i = 0; i < cloud.size(); ++i)
    if (finite3(cloud.points[i])) {
      finite[i] = 1;
      uv[i] = o.world_to_pixel(cloud.points[i].x(), cloud.points[i].y());
    }
  cv::Mat filled = index.clone();
  cv::Mat filled_z(index.size(), CV_32F, cv::Scalar(-std::numeric_limits<float>::infinity()));
  const double max_px = o.surface_fill_max_px;
  auto triangle = [&](int a, int b, int c) {
    const Eigen::Vector2d &pa = uv[size_t(a)], &pb = uv[size_t(b)], &pc = uv[size_t(c)];
    const double u0 = std::min({pa.x(), pb.x(), pc.x()}), u1 = std::max({pa.x(), pb.x(), pc.x()});
    const double v0 = std::min({pa.y(), pb.y(), pc.y()}), v1 = std::max({pa.y(), pb.y(), pc.y()});
    if (u1 - u0 > max_px || v1 - v0 > max_px || u1 < -0.5 || v1 < -0.5 || u0 > o.cols - 0.5 ||
        v0 > o.rows - 0.5)
      return;
    const float za = cloud.points[size_t(a)].z(), zb = cloud.points[size_t(b)].z(),
                zc = cloud.points[size_t(c)].z();
    const double rise = std::max({za, zb, zc}) - std::min({za, zb, zc});
    if (rise > std::max(o.surface_fill_step_m, std::max(u1 - u0, v1 - v0) * o.m_per_px)) return;
    const double area =
        (pb.x() - pa.x()) * (pc.y() - pa.y()) - (pc.x() - pa.x()) * (pb.y() - pa.y());
    if (std::abs(area) < 1e-12) return;
    const int ub = std::max(0, int(std::ceil(u0))), ue = std::min(o.cols - 1, int(std::floor(u1)));
    const int vb = std::max(0, int(std::ceil(v0))), ve = std::min(o.rows - 1, int(std::floor(v1)));
    for (int v = vb; v <= ve; ++v)
      for (int u = ub; u <= ue; ++u) {
        if (index.at<int>(v, u) >= 0) continue;  // a point fell here: the z-buffer decides
        const Eigen::Vector2d q(u, v);
        // Barycentric weights (signed areas over the triangle's): inside when none is negative.
        const double wa =
            ((pb.x() - q.x()) * (pc.y() - q.y()) - (pc.x() - q.x()) * (pb.y() - q.y())) / area;
        const double wb =
            ((pc.x() - q.x()) * (pa.y() - q.y()) - (pa.x() - q.x()) * (pc.y() - q.y())) / area;
        const double wc = 1 - wa - wb;
        constexpr double kEdge = -1e-9;
        if (wa < kEdge || wb < kEdge || wc < kEdge) continue;
        const double da = (q - pa).squaredNorm(), db = (q - pb).squaredNorm(),
                     dc = (q - pc).squaredNorm();
        const int nearest = da <= db && da <= dc ? a : (db <= dc ? b : c);
        const float z = cloud.points[size_t(nearest)].z();
        if (z > filled_z.at<float>(v, u)) {
          filled_z.at<float>(v, u) = z;
          filled.at<int>(v, u) = nearest;
        }
      }
  };
  for (int v = 0; v + 1 < h; ++v)
    for (int u = 0; u + 1 < w; ++u) {
      const int i00 = v * w + u, i10 = i00 + 1, i01 = i00 + w, i11 = i01 + 1;
      const bool f00 = finite[size_t(i00)], f10 = finite[size_t(i10)], f01 = finite[size_t(i01)],
                 f11 = finite[size_t(i11)];
      const int n = f00 + f10 + f01 + f11;
      if (n == 4) {
        triangle(i00, i10, i11);
        triangle(i00, i11, i01);
      } else if (n == 3) {
        if (!f00) triangle(i10, i11, i01);
        if (!f10) triangle(i00, i11, i01);
        if (!f01) triangle(i00, i10, i11);
        if (!f11) triangle(i00, i10, i01);
      }
    }
  index = filled;
}

// The z-buffer, then the surfaces of an organised cloud (no hole filling).
cv::Mat point_index_unfilled(const PointCloud& cloud, const SceneFromCloudOptions& o) {
  cv::Mat index(o.rows, o.cols, CV_32S, cv::Scalar(-1));
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!finite3(p)) continue;
    const Eigen::Vector2d uv = o.world_to_pixel(p.x(), p.y());
    const double fu = std::floor(uv.x() + 0.5), fv = std::floor(uv.y() + 0.5);
    if (fu < 0 || fv < 0 || fu >= o.cols || fv >= o.rows) continue;
    int& w = index.at<int>(int(fv), int(fu));
    if (w < 0 || cloud.points[size_t(w)].z() < p.z()) w = int(i);
  }
  if (o.fill_surfaces && cloud.organised() &&
      size_t(cloud.width) * size_t(cloud.height) == cloud.size())
    fill_from_surfaces(cloud, o, index);
  return index;
}

// The hole filling of scene_point_index on `index` (into `cloud`).
void fill_index_holes(const PointCloud& cloud, const SceneFromCloudOptions& o, cv::Mat& index) {
  const cv::Mat before = index.clone();
  for (int v = 0; v < o.rows; ++v)
    for (int u = 0; u < o.cols; ++u) {
      if (before.at<int>(v, u) >= 0) continue;
      int count = 0, best = -1;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int nu = u + du, nv = v + dv;
          if ((du == 0 && dv == 0) || nu < 0 || nv < 0 || nu >= o.cols || nv >= o.rows) continue;
          const int w = before.at<int>(nv, nu);
          if (w < 0) continue;
          ++count;
          if (best < 0 || cloud.points[size_t(w)].z() > cloud.points[size_t(best)].z()) best = w;
        }
      if (count >= o.fill_min_neighbours) index.at<int>(v, u) = best;
    }
}

}  // namespace

cv::Mat scene_point_index(const PointCloud& cloud, const SceneFromCloudOptions& o) {
  o.validate("scene_point_index");
  cv::Mat index = point_index_unfilled(cloud, o);
  if (o.fill_holes) fill_index_holes(cloud, o, index);
  return index;
}

namespace {

// scene_from_world_cloud with optional per-point labels (nullptr: no ground truth).
Scene scene_from_cloud_labels(const PointCloud& cloud, const SceneFromCloudOptions& o,
                              const uint16_t* labels, const std::string& family,
                              const cv::Mat& given_index = cv::Mat()) {
  const cv::Mat index = given_index.empty() ? scene_point_index(cloud, o) : given_index;
  Scene s;
  s.m_per_px = o.m_per_px;
  s.source = "cloud";
  s.rgb = cv::Mat(o.rows, o.cols, CV_8UC3, cv::Scalar(0, 0, 0));
  s.height = cv::Mat(o.rows, o.cols, CV_32F, cv::Scalar(0));
  s.valid = cv::Mat(o.rows, o.cols, CV_8U, cv::Scalar(0));
  if (labels) s.objects = cv::Mat(o.rows, o.cols, CV_16U, cv::Scalar(0));
  std::set<uint16_t> shown;
  for (int v = 0; v < o.rows; ++v)
    for (int u = 0; u < o.cols; ++u) {
      const int w = index.at<int>(v, u);
      if (w < 0) continue;
      s.height.at<float>(v, u) = std::max(0.0f, cloud.points[size_t(w)].z());
      s.valid.at<uint8_t>(v, u) = 255;
      s.rgb.at<cv::Vec3b>(v, u) =
          cloud.has_color() ? cloud.colors[size_t(w)] : cv::Vec3b(128, 128, 128);
      if (labels && labels[w]) {
        s.objects.at<uint16_t>(v, u) = labels[w];
        shown.insert(labels[w]);
      }
    }
  for (uint16_t l : shown) s.object_info.push_back({int(l), family, false, 0});
  return s;
}

}  // namespace

Scene scene_from_world_cloud(const PointCloud& cloud, const SceneFromCloudOptions& o) {
  cloud.validate("scene_from_world_cloud");
  return scene_from_cloud_labels(cloud, o, nullptr, "");
}

Scene scene_from_world_cloud(const PointCloud& cloud, const SceneFromCloudOptions& o,
                             const std::vector<uint16_t>& point_labels, const std::string& family) {
  cloud.validate("scene_from_world_cloud");
  if (point_labels.size() != cloud.size())
    fail("scene_from_world_cloud: ", point_labels.size(), " point labels for ", cloud.size(),
         " points");
  return scene_from_cloud_labels(cloud, o, point_labels.data(), family);
}

namespace {

// The options the levelling runs with: the asked grid, or the asked size (kSize) as its canvas.
SceneFromCloudOptions levelling_options(const SceneFromCloudOptions& o, const std::string& what) {
  SceneFromCloudOptions level = o;
  if (o.workspace.mode == WorkspaceMode::kSize)
    static_cast<SceneGrid&>(level) = workspace_grid({}, o, what).grid;
  level.workspace.mode = WorkspaceMode::kGrid;
  return level;
}

// The options on the workspace's grid.
SceneFromCloudOptions on_grid(const SceneFromCloudOptions& o, const SceneGrid& grid) {
  SceneFromCloudOptions out = o;
  static_cast<SceneGrid&>(out) = grid;
  out.workspace.mode = WorkspaceMode::kGrid;
  return out;
}

// A frame's label image as one label per point of its organised cloud (index v * width + u), so
// the labels travel with their points through levelling and reprojection.
std::vector<uint16_t> point_labels_of(const RgbdFrame& frame, const cv::Mat& labels,
                                      const std::string& what) {
  if (labels.size() != frame.depth.size())
    fail(what, ": labels are ", labels.cols, " x ", labels.rows, ", the depth image is ",
         frame.depth.cols, " x ", frame.depth.rows);
  if (labels.type() != CV_16U && labels.type() != CV_8U)
    fail(what, ": labels must be a 16-bit (or 8-bit) one-channel image, got type ", labels.type());
  cv::Mat l16;
  labels.convertTo(l16, CV_16U);
  std::vector<uint16_t> out(size_t(l16.total()));
  for (int v = 0; v < l16.rows; ++v)
    std::copy_n(l16.ptr<uint16_t>(v), l16.cols, out.begin() + ptrdiff_t(v) * l16.cols);
  return out;
}

}  // namespace

FrameScene scene_from_camera(const PointCloud& camera_cloud, const SceneFromCloudOptions& options,
                             const CameraCloudInfo& info) {
  const std::string what = "scene_from_camera";
  options.validate(what);
  FrameScene out;
  out.world = world_cloud_from_camera_cloud(camera_cloud, info.world_from_camera,
                                            levelling_options(options, what));
  const WorkspaceGrid ws = workspace_grid({&out.world.cloud}, options, what);
  const SceneFromCloudOptions o = on_grid(options, ws.grid);
  out.scene = info.point_labels
                  ? scene_from_world_cloud(out.world.cloud, o, *info.point_labels, info.family)
                  : scene_from_world_cloud(out.world.cloud, o);
  out.scene.camera = info.camera;
  out.scene.world_from_camera = scene_from_world(o) * out.world.world_from_camera;
  out.scene.levelling = out.world.levelling;
  out.scene.workspace = ws.record;
  if (info.segment) out.segments = segment_objects(out.world.cloud, o);
  return out;
}

FrameScene scene_from_camera(const RgbdFrame& frame, const SceneFromCloudOptions& options,
                             const cv::Mat& labels, const std::string& family, bool segment) {
  const std::string what = "scene_from_camera";
  options.validate(what);
  frame.intrinsics.validate(what + ": intrinsics");
  CameraCloudInfo info;
  if (frame.has_pose) info.world_from_camera = frame.world_from_camera;
  info.camera = frame.intrinsics;
  info.family = family;
  info.segment = segment;
  std::vector<uint16_t> point_labels;
  if (!labels.empty()) {
    point_labels = point_labels_of(frame, labels, what);
    info.point_labels = &point_labels;
  }
  FrameScene out = scene_from_camera(cloud_from_rgbd(frame), options, info);
  out.scene.source = "rgbd";
  return out;
}

FrameScene scene_from_views(const std::vector<RgbdFrame>& frames,
                            const SceneFromCloudOptions& options,
                            const std::vector<cv::Mat>& labels, const std::string& family,
                            bool segment) {
  const std::string what = "scene_from_views";
  if (frames.empty()) fail(what, ": no views given");
  if (!labels.empty() && labels.size() != frames.size())
    fail(what, ": ", labels.size(), " label images for ", frames.size(), " views");
  if (frames.size() == 1)
    return scene_from_camera(frames[0], options, labels.empty() ? cv::Mat() : labels[0], family,
                             segment);
  options.validate(what);
  std::string unposed;
  for (size_t k = 0; k < frames.size(); ++k)
    if (!frames[k].has_pose)
      unposed += (unposed.empty() ? "view " : ", view ") + std::to_string(k + 1);
  if (!unposed.empty())
    fail(what, ": views without world_from_camera cannot be fused: ", unposed, " of ",
         frames.size(), " (each camera needs its pose in the one world frame)");
  const SceneFromCloudOptions level = levelling_options(options, what);
  std::vector<WorldCloud> worlds;
  std::vector<uint16_t> fused_labels;
  bool any_labels = false, any_colour = false;
  for (const cv::Mat& l : labels) any_labels = any_labels || !l.empty();
  int offset = 0;
  for (size_t k = 0; k < frames.size(); ++k) {
    const std::string view = what + ": view " + std::to_string(k + 1);
    frames[k].intrinsics.validate(view + " intrinsics");
    worlds.push_back(world_cloud_from_camera_cloud(cloud_from_rgbd(frames[k]),
                                                   frames[k].world_from_camera, level));
    any_colour = any_colour || worlds.back().cloud.has_color();
    if (!any_labels) continue;
    std::vector<uint16_t> own(worlds.back().cloud.size(), 0);
    if (!labels[k].empty()) own = point_labels_of(frames[k], labels[k], view);
    int most = 0;
    for (uint16_t& l : own)
      if (l) {
        if (offset + l > 65535) fail(view, ": more than 65535 labels over the views");
        l = uint16_t(l + offset);
        most = std::max(most, int(l));
      }
    offset = std::max(offset, most);
    fused_labels.insert(fused_labels.end(), own.begin(), own.end());
  }
  std::vector<const PointCloud*> clouds;
  for (const WorldCloud& w : worlds) clouds.push_back(&w.cloud);
  WorkspaceGrid ws = workspace_grid(clouds, options, what);
  const SceneFromCloudOptions o = on_grid(options, ws.grid);
  FrameScene out;
  PointCloud& fused = out.world.cloud;
  for (const WorldCloud& w : worlds) {
    fused.points.insert(fused.points.end(), w.cloud.points.begin(), w.cloud.points.end());
    if (!any_colour) continue;
    if (w.cloud.has_color())
      fused.colors.insert(fused.colors.end(), w.cloud.colors.begin(), w.cloud.colors.end());
    else
      fused.colors.resize(fused.points.size(), cv::Vec3b(128, 128, 128));
  }
  fused.width = int(fused.points.size());
  fused.height = 1;
  out.world.world_from_camera = worlds[0].world_from_camera;
  out.world.levelling = worlds[0].levelling;
  // Each view's own z-buffer and surfaces (they need its camera grid), merged by the highest
  // point per pixel, then one hole filling over the fusion.
  cv::Mat index(o.rows, o.cols, CV_32S, cv::Scalar(-1));
  int first = 0;
  for (const WorldCloud& w : worlds) {
    const cv::Mat own = point_index_unfilled(w.cloud, o);
    for (int v = 0; v < o.rows; ++v)
      for (int u = 0; u < o.cols; ++u) {
        const int k = own.at<int>(v, u);
        if (k < 0) continue;
        int& m = index.at<int>(v, u);
        if (m < 0 || fused.points[size_t(m)].z() < fused.points[size_t(first + k)].z())
          m = first + k;
      }
    first += int(w.cloud.size());
  }
  if (o.fill_holes) fill_index_holes(fused, o, index);
  out.scene = scene_from_cloud_labels(fused, o, any_labels ? fused_labels.data() : nullptr,
                                      any_labels ? family : "", index);
  out.scene.source = "rgbd";
  out.scene.camera = frames[0].intrinsics;
  out.scene.world_from_camera = scene_from_world(o) * worlds[0].world_from_camera;
  out.scene.levelling = worlds[0].levelling;
  ws.record.views = int(frames.size());
  for (const WorldCloud& w : worlds) ws.record.view_levelling.push_back(w.levelling);
  out.scene.workspace = ws.record;
  if (segment) out.segments = segment_objects(fused, o);
  return out;
}

Scene scene_from_rgbd(const RgbdFrame& frame, const SceneFromCloudOptions& options) {
  return scene_from_camera(frame, options).scene;
}

Scene scene_from_rgbd(const RgbdFrame& frame, const SceneFromCloudOptions& options,
                      const cv::Mat& labels, const std::string& family) {
  if (labels.empty())  // an empty label image is a wrong size, not "no labels"
    fail("scene_from_rgbd: labels are 0 x 0, the depth image is ", frame.depth.cols, " x ",
         frame.depth.rows);
  return scene_from_camera(frame, options, labels, family).scene;
}

}  // namespace xg
