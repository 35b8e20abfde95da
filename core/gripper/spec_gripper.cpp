#include "core/gripper/spec_gripper.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/common/hash.h"

namespace xg {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Vector2d rotate(const Eigen::Vector2d& v, double a) {
  return {std::cos(a) * v.x() - std::sin(a) * v.y(), std::sin(a) * v.x() + std::cos(a) * v.y()};
}

void hash_vec(uint64_t& h, const Eigen::Vector2d& v) {
  h = fnv1a64_bytes(v.data(), sizeof(double) * 2, h);
}
void hash_num(uint64_t& h, double v) {
  h = fnv1a64_bytes(&v, sizeof v, h);
}

}  // namespace

SpecGripper::SpecGripper(GripperSpec spec) : spec_(std::move(spec)) {
  validate(spec_);
  name_ = spec_.name;
  source_ = spec_.source;
  w_min_m_ = spec_.w_min_mm / 1000.0;
  w_max_m_ = spec_.w_max_mm / 1000.0;
  // Fill defaults so that pose() is simple.
  for (FingerSpec& f : spec_.fingers) {
    if (f.law == ClosingLaw::kLinear) {
      if (f.close_dir.isZero()) f.close_dir = -f.root_mm;
      f.close_dir.normalize();
      if (f.travel_mm < 0) f.travel_mm = (spec_.w_max_mm - spec_.w_min_mm) / 2;
      if (!f.has_facing) f.facing_deg = std::atan2(f.close_dir.y(), f.close_dir.x()) / kDeg;
    } else if (!f.has_facing) {
      Eigen::Vector2d in = -f.root_mm;
      f.facing_deg = in.isZero() ? 0.0 : std::atan2(in.y(), in.x()) / kDeg;
    }
    f.has_facing = true;
    if (f.band_mm < 0) f.band_mm = spec_.band_mm;
  }
  // Reach and speed from the polygons at both ends and, for rotary fingers, the arc radius.
  uint64_t h = fnv1a64("spec-gripper-v1");
  hash_num(h, spec_.w_min_mm);
  hash_num(h, spec_.w_max_mm);
  for (size_t k = 0; k < spec_.fingers.size(); ++k) {
    const FingerSpec& f = spec_.fingers[k];
    hash_vec(h, f.root_mm);
    hash_num(h, f.law == ClosingLaw::kLinear ? 0.0 : 1.0);
    hash_vec(h, f.close_dir);
    hash_num(h, f.travel_mm);
    hash_vec(h, f.pivot_mm);
    hash_num(h, f.sweep_deg);
    hash_num(h, f.facing_deg);
    for (const auto& p : f.pad_polygon_mm) hash_vec(h, p);
    for (double s : {0.0, 0.25, 0.5, 0.75, 1.0})
      for (const auto& p : pad_polygon_m(int(k), s)) reach_m_ = std::max(reach_m_, p.norm());
    double speed = 0;
    if (f.law == ClosingLaw::kLinear) {
      speed = f.travel_mm / 1000.0;
    } else {
      double radius = 0;
      for (const auto& p : pad_polygon_m(int(k), 1.0))
        radius = std::max(radius, (p - f.pivot_mm / 1000.0).norm());
      speed = std::abs(f.sweep_deg * kDeg) * radius;
      reach_m_ = std::max(reach_m_, f.pivot_mm.norm() / 1000.0 + radius);
    }
    max_speed_m_ = std::max(max_speed_m_, speed);
  }
  hash_ = h;
}

SpecGripper::Pose SpecGripper::pose(int k, double s) const {
  const FingerSpec& f = spec_.fingers[size_t(k)];
  double closed_by = 1.0 - s;
  if (f.law == ClosingLaw::kLinear)
    return {(f.root_mm + f.close_dir * f.travel_mm * closed_by) / 1000.0, f.facing_deg * kDeg};
  double a = f.sweep_deg * kDeg * closed_by;
  Eigen::Vector2d origin = f.pivot_mm + rotate(f.root_mm - f.pivot_mm, a);
  return {origin / 1000.0, f.facing_deg * kDeg + a};
}

Eigen::Vector2d SpecGripper::contact_m(int k, double s) const {
  return pose(k, s).origin;
}

std::vector<Eigen::Vector2d> SpecGripper::pad_polygon_m(int k, double s) const {
  Pose p = pose(k, s);
  std::vector<Eigen::Vector2d> out;
  for (const auto& v : spec_.fingers[size_t(k)].pad_polygon_mm)
    out.push_back(p.origin + rotate(v / 1000.0, p.facing));
  return out;
}

void SpecGripper::rasterize_fingers(double s, const FootprintGrid& grid,
                                    std::vector<Bitmap>& out) const {
  const double c = grid.centre();
  std::vector<Eigen::Vector2d> cells;
  for (int k = 0; k < finger_count(); ++k) {
    cells.clear();
    for (const auto& p : pad_polygon_m(k, s))
      cells.emplace_back(c + p.x() / grid.cell_m, c - p.y() / grid.cell_m);
    fill_polygon(cells, out[size_t(k)]);
  }
}

void fill_polygon(const std::vector<Eigen::Vector2d>& polygon, Bitmap& out) {
  if (polygon.size() < 3) return;
  for (const auto& p : polygon)
    if (!p.allFinite()) return;
  double ymin = polygon[0].y(), ymax = ymin;
  for (const auto& p : polygon) {
    ymin = std::min(ymin, p.y());
    ymax = std::max(ymax, p.y());
  }
  // Clamped before the conversion to int: a coordinate far off the grid is no int.
  int y0 = int(std::ceil(std::clamp(ymin, 0.0, double(out.height()))));
  int y1 = int(std::floor(std::clamp(ymax, -1.0, double(out.height() - 1))));
  const double x_lo = -1.0, x_hi = double(out.width()) + 1;
  std::vector<double> xs;
  for (int y = y0; y <= y1; ++y) {
    xs.clear();
    for (size_t i = 0; i < polygon.size(); ++i) {
      const auto& a = polygon[i];
      const auto& b = polygon[(i + 1) % polygon.size()];
      // Half-open rule on y so shared vertices count once.
      if ((a.y() <= y && b.y() > y) || (b.y() <= y && a.y() > y))
        xs.push_back(a.x() + (y - a.y()) / (b.y() - a.y()) * (b.x() - a.x()));
    }
    std::sort(xs.begin(), xs.end());
    for (size_t i = 0; i + 1 < xs.size(); i += 2)
      out.set_span(y, int(std::ceil(std::clamp(xs[i], x_lo, x_hi))),
                   int(std::floor(std::clamp(xs[i + 1], x_lo, x_hi))) + 1);
  }
}

}  // namespace xg
