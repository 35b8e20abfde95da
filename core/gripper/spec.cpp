#include "core/gripper/spec.h"

#include <cctype>
#include <cmath>

#include "core/common/error.h"

namespace xg {

double polygon_area(const std::vector<Eigen::Vector2d>& polygon) {
  double a = 0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const auto& p = polygon[i];
    const auto& q = polygon[(i + 1) % polygon.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

std::vector<Eigen::Vector2d> rectangle_pad(double across_mm, double thick_mm) {
  double h = across_mm / 2;
  return {{-thick_mm, -h}, {0, -h}, {0, h}, {-thick_mm, h}};
}

namespace {

std::string where(const GripperSpec& spec) {
  return "gripper spec '" + (spec.origin.empty() ? spec.name : spec.origin) + "': ";
}

void check_finite(const GripperSpec& spec, const std::string& field, double v) {
  if (!std::isfinite(v)) fail(where(spec), field, " must be a finite number, got ", v);
}

void check_finite(const GripperSpec& spec, const std::string& field, const Eigen::Vector2d& v) {
  if (!std::isfinite(v.x()) || !std::isfinite(v.y()))
    fail(where(spec), field, " must be finite, got {", v.x(), ", ", v.y(), "}");
}

}  // namespace

std::string gripper_name_problem(const std::string& name) {
  constexpr size_t kMaxName = 100;
  if (name.empty()) return "name is missing";
  if (name.size() > kMaxName)
    return "name is " + std::to_string(name.size()) + " characters long, at most " +
           std::to_string(kMaxName);
  for (char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-'))
      return "name '" + name + "' may only use letters, digits, '_', '.', '-'";
  if (name == "." || name == "..") return "name '" + name + "' is not a file name";
  return "";
}

void validate(const GripperSpec& spec) {
  const std::string bad_name = gripper_name_problem(spec.name);
  if (!bad_name.empty()) fail(where(spec), bad_name);
  if (spec.source.empty()) fail(where(spec), "source is missing (say where the numbers came from)");
  check_finite(spec, "w_min_mm", spec.w_min_mm);
  check_finite(spec, "w_max_mm", spec.w_max_mm);
  check_finite(spec, "band_mm", spec.band_mm);
  if (spec.w_min_mm < 0) fail(where(spec), "w_min_mm must be >= 0, got ", spec.w_min_mm);
  if (spec.w_max_mm <= spec.w_min_mm)
    fail(where(spec), "w_max_mm (", spec.w_max_mm, ") must be greater than w_min_mm (",
         spec.w_min_mm, ")");
  if (spec.w_max_mm > 1000) fail(where(spec), "w_max_mm must be <= 1000, got ", spec.w_max_mm);
  if (spec.band_mm <= 0) fail(where(spec), "band_mm must be > 0, got ", spec.band_mm);
  if (spec.fingers.empty()) fail(where(spec), "fingers is empty (a gripper needs at least one)");
  if (spec.fingers.size() > 8)
    fail(where(spec), "fingers has ", spec.fingers.size(), " entries, at most 8 are supported");
  for (size_t k = 0; k < spec.fingers.size(); ++k) {
    const FingerSpec& f = spec.fingers[k];
    const std::string at = "fingers[" + std::to_string(k + 1) + "].";
    check_finite(spec, at + "root_mm", f.root_mm);
    check_finite(spec, at + "close_dir", f.close_dir);
    check_finite(spec, at + "travel_mm", f.travel_mm);
    check_finite(spec, at + "pivot_mm", f.pivot_mm);
    check_finite(spec, at + "sweep_deg", f.sweep_deg);
    check_finite(spec, at + "facing_deg", f.facing_deg);
    check_finite(spec, at + "band_mm", f.band_mm);
    if (f.law == ClosingLaw::kLinear) {
      if (f.close_dir.isZero() && f.root_mm.isZero())
        fail(where(spec), at, "close_dir is needed when root_mm is the origin");
    } else {
      if (f.sweep_deg == 0) fail(where(spec), at, "sweep_deg must be non-zero for a rotary finger");
      if (std::abs(f.sweep_deg) > 180)
        fail(where(spec), at, "sweep_deg must be within [-180, 180], got ", f.sweep_deg);
      if ((f.root_mm - f.pivot_mm).norm() < 1e-6)
        fail(where(spec), at, "pivot_mm coincides with root_mm");
    }
    if (f.pad_polygon_mm.size() < 3)
      fail(where(spec), at, "pad polygon needs at least 3 vertices, got ", f.pad_polygon_mm.size());
    for (size_t v = 0; v < f.pad_polygon_mm.size(); ++v)
      check_finite(spec, at + "pad_polygon_mm[" + std::to_string(v + 1) + "]", f.pad_polygon_mm[v]);
    if (std::abs(polygon_area(f.pad_polygon_mm)) < 1e-3)
      fail(where(spec), at, "pad polygon has zero area");
    for (const auto& p : f.pad_polygon_mm)
      if (p.norm() > 500)
        fail(where(spec), at, "pad polygon vertex is > 500 mm from the contact point");
    // Two fingers in one place draw as one: the gripper would pass the check with a finger less.
    for (size_t e = 0; e < k; ++e)
      if ((spec.fingers[e].root_mm - f.root_mm).norm() < 1e-6)
        fail(where(spec), at, "root_mm is the same as fingers[", e + 1, "].root_mm");
  }
}

}  // namespace xg
