#pragma once
// Gripper check: measures a gripper's fingertips at angle 0 (the frame of the atlas's first
// angle) and compares them with what the gripper declares. It catches the mistakes that load
// silently otherwise: fingers that close outward or never move, an empty fingertip, a finger
// count that differs from the declared one, widths that disagree with the geometry, an
// off-centre palm.
//
// The inner gap at opening s is measured in one of two ways, chosen from the layout at full open:
// - "opposed": every finger stands within 35 degrees of the closing axis (+x or -x), e.g.
//   parallel jaws, or one finger against two. The gap is the x distance between the inner edges
//   of the +x and the -x fingers (each edge read on the finger's centroid row, averaged per side).
// - "radial": otherwise (fingers around a circle). The gap is twice the mean distance from the
//   grasp centre to each finger's nearest pixel (the diameter of the circle through the
//   contacts).
// Millimetres throughout.
#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

#include "core/gripper/gripper.h"

namespace xg {

// The farthest a fingertip may lie from the grasp centre (metres): twice the largest real
// gripper's and more than xgrasp's 336 mm scenes hold; beyond it a gripper is refused.
inline constexpr double kMaxReachM = 0.3;

struct GripperCheckOptions {
  double cell_mm = 0.5;              // measuring grid (the atlas's 1.5 mm pixel over 3)
  double width_tolerance = 0.05;     // warn when |gap - W(j)| > this x w_max at some j
  double centre_tolerance_mm = 3.0;  // warn when the grasp centre is farther off than this
  double pixel_mm = 1.5;             // "moves" / "outward" need more than one atlas pixel
  int declared_fingers = 0;          // 0 = the file declares no count
};

enum class CheckSeverity { kError, kWarning };

struct CheckFinding {
  CheckSeverity severity = CheckSeverity::kError;
  std::string field;  // the file's field the finding is about ("joints", "w_max_mm", ...)
  std::string message;
};

struct FingerMeasure {
  Eigen::Vector2d centroid_open_mm{0, 0};
  Eigen::Vector2d centroid_closed_mm{0, 0};
  Eigen::Vector2d extent_open_mm{0, 0};  // bounding box size at full open (x, y)
  double area_open_mm2 = 0;
  double inner_open_mm = 0;  // distance of the inner edge from the centre, along the gap's axis
  double inner_closed_mm = 0;
};

struct GripperCheck {
  std::string gripper;
  int finger_count = 0;     // the gripper's own count
  int separate_pieces = 0;  // connected pieces of the fingertips at full open
  int declared_fingers = 0;
  std::string gap_mode;                       // "opposed" or "radial"
  std::array<double, kNumWidths> width_mm{};  // W(j)
  std::array<double, kNumWidths> gap_mm{};    // measured inner gap at W(j)'s opening
  double stroke_mm = 0;                       // gap at open - gap at closed
  Eigen::Vector2d centre_offset_mm{0, 0};     // measured grasp centre (largest of open/closed)
  double mirror_iou_x = 0;  // IoU of the open fingertips with their mirror x -> -x
  double mirror_iou_y = 0;  // ... with their mirror y -> -y
  std::vector<FingerMeasure> fingers;
  std::vector<CheckFinding> findings;

  int errors() const;
  int warnings() const;
  // Largest |gap(j) - W(j)|.
  double max_width_error_mm() const;
};

// Measures `gripper` (throws xg::Error only on an unusable grid; problems are findings).
GripperCheck check_gripper(const Gripper& gripper, const GripperCheckOptions& options = {});

// The measured inner gap (mm) at each opening, in the mode the layout at full open gives (see
// the top of this file; written to `mode` when given); NaN where a finger is empty. Used to make
// widths true to the geometry.
std::vector<double> measure_gaps_mm(const Gripper& gripper, const std::vector<double>& openings,
                                    std::string* mode = nullptr, double cell_mm = 0.5);

// A report for people: the width table, pads, centre, symmetry and the findings.
std::string format_check(const GripperCheck& check);
// Throws xg::Error "WHERE: FIELD MESSAGE; ..." listing every error (and, when `strict`, every
// warning); returns the warnings (empty when strict or none).
std::vector<std::string> enforce_check(const GripperCheck& check, const std::string& where,
                                       bool strict);

}  // namespace xg
