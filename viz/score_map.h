#pragma once
// The AWP's view of one grasp point: a score per action over the 72 x 12 (angle x width) grid as
// a colour map, angles left to right, widths bottom to top, with the chosen action outlined and
// the actions the decision rule accepts marked.
#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace xg::viz {

struct ScoreMapOptions {
  int cell_w = 8, cell_h = 16;  // pixels per angle column and per width row
  std::string title;
  std::string label = "score";  // colour bar caption
  bool low_is_good = false;     // true for distances: the colour map is reversed (bright = good)
  int chosen_angle = -1, chosen_width = -1;  // outlined when both >= 0
  cv::Mat feasible;                          // optional CV_8U 72 x 12, non-zero = rule accepts
  std::vector<double> widths_mm;             // optional, 12 values for the width axis labels
};

// BGR image of `scores` (CV_32F, 72 rows = angles x 12 columns = widths). Throws xg::Error on a
// wrong size or type, a NaN or infinite score (naming the action), a feasibility map of another
// size, or cells below 2 px.
cv::Mat score_map(const cv::Mat& scores, const ScoreMapOptions& options = {});

}  // namespace xg::viz
