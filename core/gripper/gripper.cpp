#include "core/gripper/gripper.h"

#include <algorithm>
#include <cmath>

#include "core/common/error.h"

namespace xg {

int nearest_width_index(double width, double w_min, double w_max) {
  if (!(w_max > w_min) || !std::isfinite(width)) return 0;
  const long j = std::lround((width - w_min) / (w_max - w_min) * (kNumWidths - 1));
  return int(std::clamp<long>(j, 0, kNumWidths - 1));
}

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
