#pragma once
// Gripper: what the atlas needs from any gripper, parametric (spec) or mesh (URDF). Metres.
//
// Frames: the gripper frame is top-down, looking along the approach axis; +x right, +y up, origin
// at the grasp point. Opening s in [0, 1]: s = 0 is w_min (closed), s = 1 is w_max (open).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/common/bitmap.h"

namespace xg {

// Action space (docs/design.md "Action space"): 72 angles (5 degrees apart, full circle) x 12
// widths.
inline constexpr int kNumAngles = 72;
inline constexpr int kNumWidths = 12;
inline constexpr int kNumActions = kNumAngles * kNumWidths;
inline constexpr double kAngleStepDeg = 5.0;

// The width index j in [0, 12) whose W(j) = w_min + j/11 (w_max - w_min) is nearest to width
// (any one unit for all three): round((width - w_min) / (w_max - w_min) * 11), a tie going to
// the wider index, clamped to [0, 11]; 0 when w_max <= w_min or width is not finite.
int nearest_width_index(double width, double w_min, double w_max);

// A square sampling grid in the gripper frame: `size` cells (odd), each `cell_m` wide, cell
// (x, y) centred at ((x - c) * cell_m, (c - y) * cell_m) with c = (size - 1) / 2; rows go down.
struct FootprintGrid {
  int size = 0;
  double cell_m = 0;
  double centre() const { return (size - 1) / 2.0; }
};

class Gripper {
 public:
  virtual ~Gripper() = default;

  const std::string& name() const { return name_; }
  // Where the numbers came from.
  const std::string& source() const { return source_; }
  double w_min_m() const { return w_min_m_; }
  double w_max_m() const { return w_max_m_; }
  // W_g(j) = w_min + j/11 (w_max - w_min), metres; j in [0, 12).
  double width_m(int j) const;
  // Opening s for width index j.
  static double opening(int j) { return j / double(kNumWidths - 1); }
  virtual int finger_count() const = 0;
  // "spec" or "urdf".
  virtual std::string kind() const = 0;

  // Radius (m) around the grasp point that contains every footprint point at every opening.
  virtual double reach_m() const = 0;
  // Upper bound of how far (m) any footprint point moves per unit change of s.
  virtual double max_speed_m() const = 0;
  // ORs each finger's fingertip footprint at opening s (angle 0) into out[k] (finger_count()
  // bitmaps of grid.size x grid.size).
  virtual void rasterize_fingers(double s, const FootprintGrid& grid,
                                 std::vector<Bitmap>& out) const = 0;
  // ORs the union of the fingertip footprints at opening s into `out`.
  void rasterize_footprint(double s, const FootprintGrid& grid, Bitmap& out) const;
  // Hash of everything that shapes the footprints (cache key).
  virtual uint64_t content_hash() const = 0;

 protected:
  std::string name_;
  std::string source_;
  double w_min_m_ = 0;
  double w_max_m_ = 0;
};

using GripperPtr = std::shared_ptr<const Gripper>;

}  // namespace xg
