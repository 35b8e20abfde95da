#include "viz/gripper_check.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/common/error.h"
#include "viz/plot.h"
#include "viz/scatter.h"

namespace xg::viz {

cv::Mat gripper_check_picture(const Gripper& g, const GripperCheck& check,
                              const GripperCheckPictureOptions& o) {
  if (o.size_px < 120 || o.size_px > 4000)
    fail("gripper_check_picture: size_px must be in [120, 4000], got ", o.size_px);
  if (!(g.reach_m() > 0) || !std::isfinite(g.reach_m()))
    fail("gripper_check_picture: '", g.name(), "' has no reach to draw");
  // The drawing spans the reach plus a margin; one grid cell per output pixel.
  const double half_m = g.reach_m() * 1.1;
  const int size = o.size_px | 1;
  const FootprintGrid grid{size, 2 * half_m / size};
  cv::Mat img(size, size, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto& palette = scatter_palette();
  const int n = g.finger_count();
  const double c = grid.centre();
  auto to_px = [&](const Eigen::Vector2d& mm) {
    return cv::Point2d(c + mm.x() / 1000 / grid.cell_m, c - mm.y() / 1000 / grid.cell_m);
  };
  // Closing-axis line and the grasp centre.
  cv::line(img, {0, int(c)}, {size - 1, int(c)}, cv::Scalar(225, 225, 225), 1);
  cv::line(img, {int(c), 0}, {int(c), size - 1}, cv::Scalar(225, 225, 225), 1);
  const double shades[3] = {0.25, 0.55, 1.0};  // open, half, closed
  const double openings[3] = {1.0, 0.5, 0.0};
  for (int t = 0; t < 3; ++t) {
    std::vector<Bitmap> fingers(size_t(n), Bitmap(size, size));
    g.rasterize_fingers(openings[t], grid, fingers);
    for (int k = 0; k < n; ++k) {
      cv::Scalar col = palette[size_t(k) % palette.size()];
      cv::Vec3b shade;
      for (int ch = 0; ch < 3; ++ch) shade[ch] = uchar(255 - shades[t] * (255 - col[ch]));
      for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x)
          if (fingers[size_t(k)].get(x, y)) img.at<cv::Vec3b>(y, x) = shade;
    }
  }
  for (size_t k = 0; k < check.fingers.size(); ++k) {
    const auto& f = check.fingers[k];
    cv::Point2d a = to_px(f.centroid_open_mm), b = to_px(f.centroid_closed_mm);
    cv::arrowedLine(img, a, b, cv::Scalar(40, 40, 40), 2, cv::LINE_AA, 0, 0.2);
    cv::putText(img, std::to_string(k + 1), a + cv::Point2d(6, -6), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::Point2d centre = to_px(check.centre_offset_mm);
  cv::drawMarker(img, centre, cv::Scalar(0, 0, 200), cv::MARKER_CROSS, 14, 2);
  // A 10 mm scale bar.
  const int bar = int(std::lround(0.01 / grid.cell_m));
  cv::line(img, {10, size - 12}, {10 + bar, size - 12}, cv::Scalar(0, 0, 0), 2);
  cv::putText(img, "10 mm", {14 + bar, size - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);

  char line[256];
  std::vector<std::string> caption;
  std::snprintf(line, sizeof line, "%s: %d fingers, %s gap %.1f-%.1f mm (W %.1f-%.1f mm)",
                check.gripper.c_str(), check.finger_count, check.gap_mode.c_str(),
                check.gap_mm.front(), check.gap_mm.back(), check.width_mm.front(),
                check.width_mm.back());
  caption.push_back(line);
  std::snprintf(line, sizeof line,
                "light: open, mid: half, dark: closed; arrows open -> closed; red cross: centre "
                "(%.1f, %.1f) mm",
                check.centre_offset_mm.x(), check.centre_offset_mm.y());
  caption.push_back(line);
  // Findings wrapped to the drawing's width (about 7 px per character).
  const size_t columns = std::max<size_t>(30, size_t(size / 7));
  for (const auto& f : check.findings) {
    std::string text =
        (f.severity == CheckSeverity::kError ? "ERROR " : "warning ") + f.field + ": " + f.message;
    while (text.size() > columns) {
      size_t cut = text.rfind(' ', columns);
      if (cut == std::string::npos || cut == 0) cut = columns;
      caption.push_back(text.substr(0, cut));
      text = "  " + text.substr(cut + (text[cut] == ' ' ? 1 : 0));
    }
    caption.push_back(text);
  }
  if (check.findings.empty()) caption.push_back("no errors, no warnings");
  return add_caption(img, caption);
}

}  // namespace xg::viz
