#pragma once
// SpecGripper: a gripper from a GripperSpec; pads are polygons rasterised directly.
#include <Eigen/Core>

#include <vector>

#include "core/gripper/gripper.h"
#include "core/gripper/spec.h"

namespace xg {

class SpecGripper : public Gripper {
 public:
  // Validates the spec (throws xg::Error naming the field).
  explicit SpecGripper(GripperSpec spec);

  const GripperSpec& spec() const { return spec_; }
  int finger_count() const override { return int(spec_.fingers.size()); }
  std::string kind() const override { return "spec"; }
  double reach_m() const override { return reach_m_; }
  double max_speed_m() const override { return max_speed_m_; }
  void rasterize_fingers(double s, const FootprintGrid& grid,
                         std::vector<Bitmap>& out) const override;
  uint64_t content_hash() const override { return hash_; }

  // Pad polygon of finger k at opening s, gripper frame, metres.
  std::vector<Eigen::Vector2d> pad_polygon_m(int k, double s) const;
  // Contact point of finger k at opening s, gripper frame, metres.
  Eigen::Vector2d contact_m(int k, double s) const;

 private:
  struct Pose {
    Eigen::Vector2d origin;
    double facing;  // radians
  };
  Pose pose(int k, double s) const;

  GripperSpec spec_;
  double reach_m_ = 0;
  double max_speed_m_ = 0;
  uint64_t hash_ = 0;
};

// Scanline fill: sets every cell of `out` whose centre lies inside `polygon` (even-odd rule).
// Polygon vertices are in grid cell coordinates (cell (x, y) centred at (x, y)).
void fill_polygon(const std::vector<Eigen::Vector2d>& polygon, Bitmap& out);

}  // namespace xg
