#pragma once
// GripperSpec: a parametric gripper as data (see docs/gripper-spec.md). Millimetres and degrees,
// as in the spec files; SpecGripper converts to metres. The Lua loader (scripting/) fills this
// struct; validate() checks every field and names the bad one.
#include <Eigen/Core>

#include <string>
#include <vector>

namespace xg {

enum class ClosingLaw { kLinear, kRotary };

struct FingerSpec {
  std::string name;               // "f1", "f2", ... when the file gives none
  Eigen::Vector2d root_mm{0, 0};  // contact point at full open (w_max), gripper frame
  ClosingLaw law = ClosingLaw::kLinear;
  Eigen::Vector2d close_dir{0, 0};  // linear: travel direction while closing; zero = to origin
  double travel_mm = -1;            // linear: travel from w_max to w_min; < 0 = (w_max-w_min)/2
  Eigen::Vector2d pivot_mm{0, 0};   // rotary: pivot in the palm plane
  double sweep_deg = 0;             // rotary: signed rotation open -> closed (CCW positive)
  std::vector<Eigen::Vector2d> pad_polygon_mm;  // finger frame: origin contact point, +x to object
  double facing_deg = 0;                        // finger frame +x direction at full open...
  bool has_facing = false;                      // ...used only when set
  double band_mm = -1;                          // < 0 = the gripper's band_mm
};

struct GripperSpec {
  std::string name;
  std::string source;       // where the numbers came from
  std::string description;  // optional, for humans
  std::string origin;       // the file it was read from ("" when built in code)
  double w_min_mm = 0;
  double w_max_mm = 0;
  double band_mm = 0;  // fingertip band height along the approach axis
  std::vector<FingerSpec> fingers;
};

// Throws xg::Error naming `spec.origin` and the field when the spec is invalid.
void validate(const GripperSpec& spec);

// Why `name` cannot name a gripper ("" when it can): 1 to 100 of [A-Za-z0-9_.-], not "." or
// "..". Gripper names become file names (atlas cache, sheets, label files).
std::string gripper_name_problem(const std::string& name);

// Signed area of a polygon (CCW positive), in the polygon's units squared.
double polygon_area(const std::vector<Eigen::Vector2d>& polygon);

// The rectangle pad shorthand: `across` wide, `thick` deep behind the contact point.
std::vector<Eigen::Vector2d> rectangle_pad(double across_mm, double thick_mm);

}  // namespace xg
