#include "core/gripper/gripper.h"

#include "core/common/error.h"

namespace xg {

double Gripper::width_m(int j) const {
  if (j < 0 || j >= kNumWidths) fail("Gripper::width_m: width index ", j, " is outside [0, 12)");
  return w_min_m_ + opening(j) * (w_max_m_ - w_min_m_);
}

void Gripper::rasterize_footprint(double s, const FootprintGrid& grid, Bitmap& out) const {
  std::vector<Bitmap> fingers(size_t(finger_count()), Bitmap(grid.size, grid.size));
  rasterize_fingers(s, grid, fingers);
  for (const Bitmap& f : fingers) out |= f;
}

}  // namespace xg
